#!/usr/bin/env bash
# A host plugin linked with the shrec staticlib must export only its own
# symbols. usage: check_exports.sh PLUGIN.so CONTROL.so
# CONTROL.so is the same plugin linked without --exclude-libs: it must show
# the archive's symbols, or this check could not fail.
set -euo pipefail
own='^(host_plugin_triangles|_init|_fini|__bss_start|_edata|_end)$'
defined() { nm -D --defined-only "$1" | awk '{ print $NF }'; }
foreign=$(defined "$1" | grep -Ev "$own" || true)
control=$(defined "$2" | grep -Ev "$own" | wc -l)
echo "$1: $(defined "$1" | wc -l) exported symbols: $(defined "$1" | tr '\n' ' ')"
echo "$2 (no --exclude-libs): $control foreign exported symbols, e.g. $(defined "$2" | grep -Ev "$own" | grep -m3 -E 'rust|_ZN' | tr '\n' ' ')"
if [ -n "$foreign" ]; then
  echo "FAIL: foreign symbols exported by $1:"
  echo "$foreign" | head -20
  exit 1
fi
if [ "$control" -lt 100 ]; then
  echo "FAIL: the control library exports only $control foreign symbols; the check proves nothing"
  exit 1
fi
echo "exports: only the plugin's own"
