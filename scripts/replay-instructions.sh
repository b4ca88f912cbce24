#!/usr/bin/env bash
# The ideal RSA's own costs counted in instructions, which a busy machine does not disturb:
# scripts/replay-instructions.sh [build-dir, build/release] [res, 128] [scene ...].
# Runs build-dir/examples/bench_replay once per scene under callgrind (one repeat, one pass:
# a capture run and a recorded run through the recorder, a plain run, one pass each of the
# replay, the oracle and the bare tests) and prints per scene, from the functions' inclusive
# instruction counts:
#   recorder      instructions of the recorder's own (its calls less the RSA's queries inside
#                 them) per run, and as a share of a plain run of the testing procedure;
#   replayer      instructions of the replay shooter above the oracle's, per run, and as a share
#                 of the single tests' (the oracle's callees).
# Instructions are not time: a stall costs none and a cheap instruction as much as a dear one;
# bench_replay gives the times. Needs valgrind; scenes default to the ten SPD ones at paper size.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$root/build/release}"
res="${2:-128}"
shift $(( $# > 2 ? 2 : $# ))
scenes=("$@")
[ ${#scenes[@]} -gt 0 ] || scenes=(balls:4 gears:4 jacks:4 lattice:12 mount:6 rings:7 sombrero:2 teapot:12 tetra:6 tree:11)
bench="$build/examples/bench_replay"
[ -x "$bench" ] || { echo "replay-instructions.sh: $bench missing (build it first)"; exit 1; }
command -v valgrind > /dev/null || { echo "replay-instructions.sh: valgrind missing (apt-get install valgrind)"; exit 1; }
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
for s in "${scenes[@]}"; do
  echo "callgrind: $s ..." >&2
  valgrind --tool=callgrind --callgrind-out-file="$out/$s.cg" "$bench" --res "$res" --repeats 1 --passes 1 "$s" \
    > "$out/$s.txt" 2> "$out/$s.err" || { cat "$out/$s.err" >&2; exit 1; }
done
/usr/bin/env python3 - "$out" "$res" "${scenes[@]}" <<'PY'
import re, subprocess, sys
out, res, scenes = sys.argv[1], sys.argv[2], sys.argv[3:]

def costs(path, inclusive):
    text = subprocess.run(['callgrind_annotate', '--inclusive=' + ('yes' if inclusive else 'no'), '--threshold=100', path],
                          capture_output=True, text=True, check=True).stdout
    d = {}
    for line in text.splitlines():
        m = re.match(r'\s*([\d,]+) \([^)]*\)\s+\S*?:(.*)', line)
        if m:
            d.setdefault(m.group(2), int(m.group(1).replace(',', '')))
    return d

def total(d, *prefixes):
    return sum(v for k, v in d.items() if k.startswith(prefixes))

print('Ideal RSA costs in instructions (callgrind), kdtree, SPD procedure at %sx%s, one run each' % (res, res))
print('%-11s %14s %12s %9s %12s %9s' % ('scene', 'TR instr', 'recorder', 'of TR', 'replayer', 'of tests'))
for s in scenes:
    path = '%s/%s.cg' % (out, s)
    inc, own = costs(path, True), costs(path, False)
    rec = total(inc, 'rayprobe::rsa::recording_shooter::closest(', 'rayprobe::rsa::recording_shooter::occluded(')
    rsa = total(inc, 'rayprobe::rsa::rsa_shooter<rayprobe::rsa::kdtree, rayprobe::no_counts>::closest(',
                'rayprobe::rsa::rsa_shooter<rayprobe::rsa::kdtree, rayprobe::no_counts>::occluded(')
    trace = total(inc, 'rayprobe::tp::trace_spd(')
    capture = total(own, 'rayprobe::rsa::capturing_shooter::')
    # Two runs go through the recorder (the capture and the recorded run), three ask the RSA.
    recorder = rec / 2 - rsa / 3
    plain = (trace - 2 * recorder - capture) / 3
    replay = total(inc, 'rayprobe::rsa::replay_shooter::closest(', 'rayprobe::rsa::replay_shooter::occluded(')
    oracle = total(inc, '(anonymous namespace)::oracle::closest(', '(anonymous namespace)::oracle::occluded(')
    tests = oracle - total(own, '(anonymous namespace)::oracle::closest(', '(anonymous namespace)::oracle::occluded(')
    print('%-11s %14.0f %12.0f %8.2f%% %12.0f %8.2f%%' % (s, plain, recorder, 100 * recorder / plain,
                                                       replay - oracle, 100 * (replay - oracle) / tests))
PY
