#!/bin/sh
# An interrupted `rayprobe measure` stops its renderer and leaves no temporary directory.
# usage: measure_interrupt.sh <rayprobe> <tracer> <scratch dir>
# Runs the measurement with TMPDIR set to an empty scratch directory, waits (polling, at most a
# minute) until a run's log appears in its work directory, sends SIGTERM, and checks that the
# program died of the signal (exit 143), that no tracer of its is left running, and that the
# scratch directory is empty again.
prog=$1
tracer=$2
scratch=$3
rm -rf "$scratch"
mkdir -p "$scratch"
TMPDIR="$scratch" "$prog" measure --estimator per-call --repeats 50 --warmup 0 -- \
  "$tracer" --scene balls:3 --res 128 2>"$scratch.stderr" &
pid=$!
i=0
seen=0
while [ $i -lt 600 ]; do
  for f in "$scratch"/rayprobe-measure-*/*.log; do
    if [ -e "$f" ]; then seen=1; fi
  done
  if [ $seen -eq 1 ]; then break; fi
  sleep 0.1
  i=$((i + 1))
done
if [ $seen -ne 1 ]; then
  echo "no run of the measurement started within a minute"
  kill -KILL $pid 2>/dev/null
  cat "$scratch.stderr"
  exit 1
fi
kill -TERM $pid
wait $pid
rc=$?
if [ $rc -ne 143 ]; then
  echo "expected the program to die of SIGTERM (exit 143), it exited $rc"
  cat "$scratch.stderr"
  exit 1
fi
left=$(ls -A "$scratch")
if [ -n "$left" ]; then
  echo "left behind in TMPDIR after SIGTERM: $left"
  exit 1
fi
if pgrep -f "$tracer --scene balls:3 --res 128" >/dev/null 2>&1; then
  echo "a tracer process of the measurement is still running"
  exit 1
fi
echo "stopped during a run (exit $rc), nothing left behind"
exit 0
