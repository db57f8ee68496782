// grf_mujoco.cole: the Cole (1995) ground force as a native MuJoCo passive
// force plugin.  The same law as grf_mujoco/ground.py (tests check the two
// agree to round-off), for runs without a Python callback: no GIL, so
// mujoco.rollout and threads run it in parallel.
//
//   F = Ac*[a*(-x1)^b + c*(-x1)^d*s(-xdot1)] for x1 < 0, 0 otherwise,
//   s(u) = sign(u)*|u|^e, and F >= 0 when clamp is 1.
//
// The coefficients and the clamp are read from the model's <custom>
// numerics cole_Ac .. cole_e and cole_clamp, at every force evaluation, so
// that writing them into a compiled model (grf_mujoco.engine.fast) changes
// the force; a value without its numeric comes from the instance's config
// (attributes Ac .. e, clamp), where a coefficient is parsed, and refused when
// it is not a number, even where a numeric overrides it.  The force is added
// to qfrc_passive of joint "x1" (config "joint") at every force evaluation
// (each RK4 stage).  A <sensor><plugin instance=.../></sensor> of the instance
// reads the same force (N, one value) at mj_forward's velocity stage, so a
// user's own loop sees it without grf_mujoco, and any MuJoCo viewer draws it
// as an arrow (visualize).  Built against MuJoCo 4.0.1 only: the plugin ABI
// belongs to one version.

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <mujoco/mjplugin.h>
#include <mujoco/mujoco.h>

static const char* kAttributes[] = {"Ac", "a", "b", "c", "d", "e", "clamp", "joint"};
static const char* kNumerics[] = {"cole_Ac", "cole_a", "cole_b", "cole_c",
                                  "cole_d",  "cole_e", "cole_clamp"};
enum { kNumCoeffs = 6, kNumValues = 7, kNumAttributes = 8 };
// The arrow's scale and colour: those of grf_mujoco.video.scene (ARROW_M_PER_BW,
// FZ_RGBA; tests/test_plugin_files.py checks the scale), and where it stands:
// behind the heel, up from the ground.
static const double kArrowMetresPerBW = 0.15, kArrowWidth = 0.016, kArrowBehind = 0.12;
static const float kArrowRgba[4] = {0.85f, 0.1f, 0.1f, 1.0f};

typedef struct {
  const mjModel* model;  // the model the addresses below were read from
  double value[kNumValues];  // from the config: Ac, a, b, c, d, e, clamp
  int numadr[kNumValues];  // address of each value in numeric_data, or -1
  int qadr;
  int dofadr;
  int sensoradr;  // address in sensordata of the instance's sensor, or -1
} ColeCache;

// The address in numeric_data of the numeric `name`, or -1 if there is none.
static int numeric_address(const mjModel* m, const char* name) {
  int id = mj_name2id(m, mjOBJ_NUMERIC, name);
  return (id >= 0 && m->numeric_size[id] >= 1) ? m->numeric_adr[id] : -1;
}

// One config value: 0 when read (or absent, *value untouched), -1 when bad.
static int config_value(const mjModel* m, int instance, const char* key, double* value) {
  const char* text = mj_getPluginConfig(m, instance, key);
  char* end = NULL;
  if (!text || !text[0]) return 0;
  double v = strtod(text, &end);
  if (end == text || !isfinite(v)) {
    mju_warning("grf_mujoco.cole: config '%s' = '%s' is not a number", key, text);
    return -1;
  }
  *value = v;
  return 0;
}

// rollout, batch and sysid reuse one mjData with several models: re-read
// the addresses whenever the model pointer changes.
static int read_config(const mjModel* m, int instance, ColeCache* cache) {
  for (int i = 0; i < kNumCoeffs; i++) {
    cache->value[i] = NAN;
    if (config_value(m, instance, kAttributes[i], &cache->value[i]) != 0) return -1;
    cache->numadr[i] = numeric_address(m, kNumerics[i]);
    if (cache->numadr[i] < 0 && isnan(cache->value[i])) {
      mju_warning("grf_mujoco.cole: config '%s' is missing (and no numeric '%s')",
                  kAttributes[i], kNumerics[i]);
      return -1;
    }
  }
  // the clamp as it always was read: absent is 1, any text strtod reads as 0 is 0
  // (grf_mujoco.model.contract refuses a config clamp that is not a number)
  const char* clamp = mj_getPluginConfig(m, instance, "clamp");
  cache->value[kNumCoeffs] = (clamp && clamp[0]) ? (strtod(clamp, NULL) != 0.0) : 1.0;
  cache->numadr[kNumCoeffs] = numeric_address(m, kNumerics[kNumCoeffs]);
  const char* joint = mj_getPluginConfig(m, instance, "joint");
  int id = mj_name2id(m, mjOBJ_JOINT, (joint && joint[0]) ? joint : "x1");
  if (id < 0 || m->jnt_type[id] != mjJNT_SLIDE) {
    mju_warning("grf_mujoco.cole: no slide joint named '%s'", (joint && joint[0]) ? joint : "x1");
    return -1;
  }
  cache->qadr = m->jnt_qposadr[id];
  cache->dofadr = m->jnt_dofadr[id];
  cache->sensoradr = -1;
  for (int i = 0; i < m->nsensor; i++) {
    if (m->sensor_type[i] == mjSENS_PLUGIN && m->sensor_plugin[i] == instance) {
      cache->sensoradr = m->sensor_adr[i];
      break;
    }
  }
  cache->model = m;
  return 0;
}

static double cole_force(double x1, double xdot1, const double* k, int clamp) {
  if (x1 >= 0.0) return 0.0;
  double pen = -x1, u = -xdot1;
  double s = (u == 0.0) ? 0.0 : copysign(pow(fabs(u), k[5]), u);
  double f = k[0] * (k[1] * pow(pen, k[2]) + k[3] * pow(pen, k[4]) * s);
  return (clamp && f < 0.0) ? 0.0 : f;
}

static int cole_nstate(const mjModel* m, int instance) { return 0; }

// the sensor holds one number: the vertical GRF (N)
static int cole_nsensordata(const mjModel* m, int instance, int sensor_id) { return 1; }

static int cole_init(const mjModel* m, mjData* d, int instance) {
  ColeCache* cache = (ColeCache*)calloc(1, sizeof(ColeCache));
  if (!cache) return -1;
  if (read_config(m, instance, cache) != 0) {
    free(cache);
    return -1;
  }
  d->plugin_data[instance] = (uintptr_t)cache;
  return 0;
}

static void cole_destroy(mjData* d, int instance) {
  free((void*)d->plugin_data[instance]);
  d->plugin_data[instance] = 0;
}

static void cole_copy(mjData* dest, const mjModel* m, const mjData* src, int instance) {
  ColeCache* cache = (ColeCache*)calloc(1, sizeof(ColeCache));
  if (cache) memcpy(cache, (const void*)src->plugin_data[instance], sizeof(ColeCache));
  dest->plugin_data[instance] = (uintptr_t)cache;
}

static void cole_reset(const mjModel* m, mjtNum* state, void* data, int instance) {}

// The force at d's state, with the coefficients of the numerics (or the config).
static double current_force(const mjModel* m, const mjData* d, const ColeCache* cache) {
  double k[kNumValues];
  for (int i = 0; i < kNumValues; i++) {
    k[i] = cache->numadr[i] >= 0 ? m->numeric_data[cache->numadr[i]] : cache->value[i];
  }
  return cole_force(d->qpos[cache->qadr], d->qvel[cache->dofadr], k, k[kNumCoeffs] != 0.0);
}

static void cole_compute(const mjModel* m, mjData* d, int instance, int capability_bit) {
  if (!(capability_bit & (mjPLUGIN_PASSIVE | mjPLUGIN_SENSOR))) return;
  ColeCache* cache = (ColeCache*)d->plugin_data[instance];
  if (!cache || (cache->model != m && read_config(m, instance, cache) != 0)) return;
  if ((capability_bit & mjPLUGIN_SENSOR) && cache->sensoradr < 0) return;
  double f = current_force(m, d, cache);
  if (capability_bit & mjPLUGIN_PASSIVE) d->qfrc_passive[cache->dofadr] += f;
  if (capability_bit & mjPLUGIN_SENSOR) d->sensordata[cache->sensoradr] = f;
}

// The force as an arrow, kArrowMetresPerBW long per body weight.  A viewer may
// pass a copy of the data without plugin_data: the config is read afresh.
static void cole_visualize(const mjModel* m, mjData* d, const mjvOption* opt, mjvScene* scn,
                           int instance) {
  ColeCache cache;
  if (scn->ngeom >= scn->maxgeom || read_config(m, instance, &cache) != 0) return;
  double weight = mj_getTotalmass(m) * -m->opt.gravity[2];
  double f = current_force(m, d, &cache);
  if (!(f > 0.0) || !(weight > 0.0)) return;
  const double* foot = d->xpos + 3 * m->dof_bodyid[cache.dofadr];
  mjtNum from[3] = {foot[0] - kArrowBehind, foot[1], 0.0};
  mjtNum to[3] = {from[0], from[1], kArrowMetresPerBW * f / weight};
  mjvGeom* g = scn->geoms + scn->ngeom++;
  mjv_initGeom(g, mjGEOM_ARROW, NULL, NULL, NULL, kArrowRgba);
  mjv_connector(g, mjGEOM_ARROW, kArrowWidth, from, to);
  g->size[2] *= 2;  // MuJoCo 4.0.1 draws an arrow half as long (as grf_mujoco.video.geoms.arrow)
  g->category = mjCAT_DECOR;
}

mjPLUGIN_LIB_INIT(grf_mujoco_cole) {
  mjpPlugin plugin;
  mjp_defaultPlugin(&plugin);
  plugin.name = "grf_mujoco.cole";
  plugin.capabilityflags = mjPLUGIN_PASSIVE | mjPLUGIN_SENSOR;
  plugin.needstage = mjSTAGE_VEL;  // the sensor needs qpos and qvel only
  plugin.nattribute = kNumAttributes;
  plugin.attributes = kAttributes;
  plugin.nstate = cole_nstate;
  plugin.nsensordata = cole_nsensordata;
  plugin.init = cole_init;
  plugin.destroy = cole_destroy;
  plugin.copy = cole_copy;
  plugin.reset = cole_reset;
  plugin.compute = cole_compute;
  plugin.visualize = cole_visualize;
  mjp_registerPlugin(&plugin);
}
