#!/bin/sh
# Runs a command as one run of `rayprobe measure`, changed in one phase, for the tests of its
# refusals:
#   phase_wrapper.sh diverge CMD ARGS...  the replays run CMD ARGS --light-shift 0.5 (other shadow rays)
#   phase_wrapper.sh fail CMD ARGS...     the timed runs exit with status 3 before running CMD
#   phase_wrapper.sh silent CMD ARGS...   the timed runs exit with status 0 without running CMD (no report)
mode=$1
shift
case "$mode:$RAYPROBE_PHASE" in
  diverge:replay*) exec "$@" --light-shift 0.5 ;;
  fail:time) echo "phase_wrapper: failing the timed run" >&2; exit 3 ;;
  silent:time) exit 0 ;;
esac
exec "$@"
