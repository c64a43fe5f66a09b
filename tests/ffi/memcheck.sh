#!/usr/bin/env bash
# Run a program under valgrind's memcheck and fail on any error or leak
# whose stack passes through shrec (our Rust code, the cxx bridge, or the
# C API); the interpreter's or the C library's own are not ours to fix.
# usage: memcheck.sh VALGRIND PROGRAM ARGS...
set -uo pipefail
valgrind=$1
shift
log=$(mktemp)
"$valgrind" --tool=memcheck --leak-check=full --show-leak-kinds=definite,indirect \
  --errors-for-leak-kinds=definite,indirect --num-callers=40 --log-file="$log" "$@"
status=$?
grep -E "ERROR SUMMARY|definitely lost|indirectly lost" "$log" | sed 's/^==[0-9]*== //'
# Each record is a block of lines after a blank line; keep those that name us.
ours=$(sed -E 's/^==[0-9]+== ?//' "$log" |
  awk -v RS= '/(shrec|cxxbridge)/ && /(Invalid|uninitialised|definitely lost|indirectly lost|Mismatched|overlap)/')
rm -f "$log"
if [ -n "$ours" ]; then
  echo "FAIL: memcheck records in shrec's code:"
  echo "$ours" | head -80
  exit 1
fi
if [ "$status" != 0 ]; then
  echo "FAIL: the program exited with $status"
  exit 1
fi
echo "memcheck: no error or leak in shrec's code"
