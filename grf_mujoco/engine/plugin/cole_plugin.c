// grf_mujoco.cole: the Cole (1995) ground force as a native MuJoCo passive
// force plugin.  The same law as grf_mujoco/ground.py (tests check the two
// agree to round-off), for runs without a Python callback: no GIL, so
// mujoco.rollout and threads run it in parallel.
//
//   F = Ac*[a*(-x1)^b + c*(-x1)^d*s(-xdot1)] for x1 < 0, 0 otherwise,
//   s(u) = sign(u)*|u|^e, and F >= 0 when clamp is 1.
//
// The force is added to qfrc_passive of joint "x1" at every force
// evaluation (each RK4 stage).  Built against MuJoCo 4.0.1 only: the plugin
// ABI belongs to one version.

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <mujoco/mjplugin.h>
#include <mujoco/mujoco.h>

static const char* kAttributes[] = {"Ac", "a", "b", "c", "d", "e", "clamp", "joint"};
enum { kNumCoeffs = 6, kNumAttributes = 8 };

typedef struct {
  const mjModel* model;  // the model the cache below was read from
  double coeff[kNumCoeffs];
  int clamp;
  int qadr;
  int dofadr;
} ColeCache;

// rollout, batch and sysid reuse one mjData with several models: re-read
// the configuration whenever the model pointer changes.
static int read_config(const mjModel* m, int instance, ColeCache* cache) {
  for (int i = 0; i < kNumCoeffs; i++) {
    const char* text = mj_getPluginConfig(m, instance, kAttributes[i]);
    char* end = NULL;
    if (!text || !text[0]) {
      mju_warning("grf_mujoco.cole: config '%s' is missing", kAttributes[i]);
      return -1;
    }
    cache->coeff[i] = strtod(text, &end);
    if (end == text || !isfinite(cache->coeff[i])) {
      mju_warning("grf_mujoco.cole: config '%s' = '%s' is not a number", kAttributes[i], text);
      return -1;
    }
  }
  const char* clamp = mj_getPluginConfig(m, instance, "clamp");
  cache->clamp = (clamp && clamp[0]) ? (strtod(clamp, NULL) != 0.0) : 1;
  const char* joint = mj_getPluginConfig(m, instance, "joint");
  int id = mj_name2id(m, mjOBJ_JOINT, (joint && joint[0]) ? joint : "x1");
  if (id < 0 || m->jnt_type[id] != mjJNT_SLIDE) {
    mju_warning("grf_mujoco.cole: no slide joint named '%s'", (joint && joint[0]) ? joint : "x1");
    return -1;
  }
  cache->qadr = m->jnt_qposadr[id];
  cache->dofadr = m->jnt_dofadr[id];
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

static void cole_compute(const mjModel* m, mjData* d, int instance, int capability_bit) {
  if (!(capability_bit & mjPLUGIN_PASSIVE)) return;
  ColeCache* cache = (ColeCache*)d->plugin_data[instance];
  if (!cache || (cache->model != m && read_config(m, instance, cache) != 0)) return;
  d->qfrc_passive[cache->dofadr] +=
      cole_force(d->qpos[cache->qadr], d->qvel[cache->dofadr], cache->coeff, cache->clamp);
}

mjPLUGIN_LIB_INIT(grf_mujoco_cole) {
  mjpPlugin plugin;
  mjp_defaultPlugin(&plugin);
  plugin.name = "grf_mujoco.cole";
  plugin.capabilityflags = mjPLUGIN_PASSIVE;
  plugin.nattribute = kNumAttributes;
  plugin.attributes = kAttributes;
  plugin.nstate = cole_nstate;
  plugin.init = cole_init;
  plugin.destroy = cole_destroy;
  plugin.copy = cole_copy;
  plugin.reset = cole_reset;
  plugin.compute = cole_compute;
  mjp_registerPlugin(&plugin);
}
