"""Which ``Host`` headers the explorer answers: the names of the address it is bound to.

DNS rebinding: a web site the user visits points its own name at the
explorer's address, and its scripts then read the explorer as their own
origin.  The one thing such a request cannot fake is its ``Host`` header
(the attacker's name), so the explorer answers only the names its address
has:

* bound to a loopback address (``127.0.0.1``, ``127.0.0.2``, ``::1``,
  ``localhost``): ``localhost`` and loopback IP literals;
* bound to another address: that address as an IP literal;
* bound to every address (``0.0.0.0``, ``::``): any IP literal and this
  machine's own names (``socket.gethostname()``, its FQDN), with
  ``localhost``;

and, in each case, the ``--host`` text as typed.  An IP literal is never a
rebinding: the browser's origin is then that IP itself.
"""

from __future__ import annotations

import ipaddress
import socket
from collections.abc import Callable, Collection


def host_name(header: str) -> str | None:
    """The name in a ``Host`` header, without its port, lower case; None when malformed."""
    value = header.strip().lower()
    if value.startswith("["):
        end = value.find("]")
        rest = value[end + 1 :]
        if end < 0 or (rest and not (rest.startswith(":") and rest[1:].isdigit())):
            return None
        return value[1:end] or None
    name, _, port = value.partition(":")
    if port and not port.isdigit():
        return None
    return name or None


def _ip(name: str) -> ipaddress.IPv4Address | ipaddress.IPv6Address | None:
    try:
        return ipaddress.ip_address(name)
    except ValueError:
        return None


def _resolved(bind: str) -> list[ipaddress.IPv4Address | ipaddress.IPv6Address]:
    ip = _ip(bind.strip("[]"))
    if ip is not None:
        return [ip]
    try:
        infos = socket.getaddrinfo(bind, None, type=socket.SOCK_STREAM)
    except (OSError, UnicodeError):
        return []
    return [ip for info in infos if (ip := _ip(str(info[4][0]).split("%")[0])) is not None]


def host_rule(bind: str, *, exact: Collection[str] | None = None) -> Callable[[str], bool]:
    """A test of a ``Host`` header for an explorer bound to ``bind`` (as the module says).

    ``exact``: answer just these names instead (their ports ignored).
    """
    if exact is not None:
        names = {n.strip("[]").lower() for n in exact}
        return lambda header: host_name(header) in names
    typed = bind.strip("[]").lower()
    addresses = _resolved(bind)
    wildcard = any(ip.is_unspecified for ip in addresses)
    loopback = bool(addresses) and all(ip.is_loopback for ip in addresses)
    names = {typed}
    if wildcard or loopback:
        names.add("localhost")
    if wildcard:
        names |= {socket.gethostname().lower(), socket.getfqdn().lower()}

    def allowed(header: str) -> bool:
        name = host_name(header)
        if name is None:
            return False
        if name in names:
            return True
        ip = _ip(name)
        if ip is None:
            return False
        return wildcard or ip in addresses or (loopback and ip.is_loopback)

    return allowed
