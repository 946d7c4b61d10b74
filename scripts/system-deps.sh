#!/usr/bin/env bash
# System packages the tests use: Debian's chromium (browser tests, driven by Playwright,
# never a downloaded browser) and PostgreSQL (database tests on loopback). Installed only
# when missing and we are root; otherwise the tests that need them skip and say why.
set -uo pipefail
need=()
command -v chromium >/dev/null 2>&1 || need+=(chromium)
ls /usr/lib/postgresql/*/bin/initdb >/dev/null 2>&1 || need+=(postgresql)
if [ ${#need[@]} -eq 0 ]; then exit 0; fi
if [ "$(id -u)" != 0 ]; then
  echo "system-deps: missing ${need[*]} and not root; the tests that need them will be skipped" >&2
  exit 0
fi
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq >/dev/null && apt-get install -y -qq "${need[@]}" >/dev/null \
  || echo "system-deps: could not install ${need[*]}; the tests that need them will be skipped" >&2
exit 0
