#!/usr/bin/env bash
# Fetch POV-Ray 3.7 from Debian's source package, insert rayprobe's hook lines at anchors found by
# pattern, build it with rayprobe's headers on the include path, and measure SPD scenes.
# Usage: scripts/povray.sh [--dir DIR] [fetch|patch|build|measure|all]...   (default: all)
set -euo pipefail
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
work="$repo/build/povray"
steps=()
while [ $# -gt 0 ]; do
  case "$1" in
    --dir) work=$(realpath -m "$2"); shift 2 ;;
    fetch|patch|build|measure|all) steps+=("$1"); shift ;;
    *) echo "povray.sh: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
[ ${#steps[@]} -eq 0 ] && steps=(all)
mkdir -p "$work"

src_dir() { find "$work" -maxdepth 1 -type d -name 'povray-3.7*' | sort | tail -n 1; }

# A deb-src entry for each of the machine's own `deb` sources of its distribution (the same URIs,
# suites and components; deb822 *.sources and one-line *.list files alike), unless apt already
# has a deb-src entry. A source whose suite is not the distribution's (a vendor's repository) is
# left out: it may carry no sources, and apt-get update would fail on it.
deb_src_entries() {
  /usr/bin/python3 - <<'PY'
import glob, os, re, sys

codename = ''
for path in ('/etc/os-release', '/usr/lib/os-release'):
    if os.path.isfile(path):
        for l in open(path):
            m = re.match(r'^VERSION_CODENAME="?([^"\n]*)"?', l)
            if m: codename = m.group(1)
        break
def ours(suite):
    return not codename or suite == codename or suite.startswith(codename + '-')

files = (['/etc/apt/sources.list'] if os.path.isfile('/etc/apt/sources.list') else []) + \
        sorted(glob.glob('/etc/apt/sources.list.d/*.list')) + sorted(glob.glob('/etc/apt/sources.list.d/*.sources'))
have_src, out = False, []
for path in files:
    text = open(path, encoding='utf-8', errors='replace').read()
    if path.endswith('.list'):
        for n, l in enumerate(text.split('\n'), 1):
            l = l.split('#', 1)[0].strip()
            m = re.match(r'^(deb|deb-src)\s+(\[[^\]]*\]\s+)?(\S+)\s+(\S+)\s*(.*)$', l)
            if not m:
                continue
            if m.group(1) == 'deb-src':
                have_src = True
            elif ours(m.group(4)):
                out.append('deb-src %s%s %s %s' % (m.group(2) or '', m.group(3), m.group(4), m.group(5)))
        continue
    for stanza in re.split(r'\n\s*\n', text):
        fields, key = {}, None
        for l in stanza.split('\n'):
            if l.startswith('#') or not l.strip():
                continue
            if l[0] in ' \t' and key:
                fields[key] += ' ' + l.strip()
                continue
            key, _, value = l.partition(':')
            key = key.strip().lower(); fields[key] = value.strip()
        if fields.get('enabled', 'yes').lower() == 'no' or 'types' not in fields:
            continue
        types = fields['types'].split()
        if 'deb-src' in types:
            have_src = True
        if 'deb' not in types:
            continue
        suites = [s for s in fields.get('suites', '').split() if ours(s)]
        if not suites or 'uris' not in fields:
            continue
        entry = ['Types: deb-src', 'URIs: ' + fields['uris'], 'Suites: ' + ' '.join(suites)]
        if 'components' in fields:
            entry.append('Components: ' + fields['components'])
        for k, name in (('signed-by', 'Signed-By'), ('architectures', 'Architectures'), ('trusted', 'Trusted')):
            if k in fields:
                entry.append('%s: %s' % (name, fields[k]))
        out.append('\n'.join(entry))
if have_src:
    sys.exit(0)
if not out:
    sys.stderr.write('povray.sh: no deb source of this distribution%s in /etc/apt/sources.list or '
                     '/etc/apt/sources.list.d/ to derive a deb-src entry from\n' % (' (%s)' % codename if codename else ''))
    sys.exit(1)
# One-line entries go into a .list file, deb822 stanzas into a .sources file; mark which.
print('\n\n'.join(out))
PY
}

fetch() {
  local entries
  entries=$(deb_src_entries)
  if [ -n "$entries" ]; then
    if printf '%s\n' "$entries" | grep -q '^deb-src '; then
      printf '%s\n' "$entries" | grep '^deb-src ' > /etc/apt/sources.list.d/rayprobe-deb-src.list
    fi
    if printf '%s\n' "$entries" | grep -q '^Types: deb-src'; then
      printf '%s\n' "$entries" | awk '/^deb-src /{next} {print}' > /etc/apt/sources.list.d/rayprobe-deb-src.sources
    fi
    echo "povray.sh: added deb-src entries derived from the machine's deb sources:" >&2
    cat /etc/apt/sources.list.d/rayprobe-deb-src.* >&2
    apt-get update
  fi
  if [ -z "$(src_dir)" ]; then
    (cd "$work" && apt-get source povray)
  fi
  apt-get build-dep -y povray
}

configure_tree() {
  local src; src=$(src_dir)
  [ -f "$src/unix/config.h" ] && [ -f "$src/Makefile" ] && return 0
  # As debian/rules does: the system's autoconf macros and libraries, not the bundled ones.
  (cd "$src/unix/config" && for ax in *.m4; do
     if [ ! -h "$ax" ] && [ -f "/usr/share/aclocal/$ax" ]; then mv "$ax" "$ax.dist"; ln -s "/usr/share/aclocal/$ax"; fi
   done)
  if [ -d "$src/libraries" ] && [ ! -d "$src/libraries.donotuse" ]; then mv "$src/libraries" "$src/libraries.donotuse"; fi
  (cd "$src/unix" && ./prebuild.sh)
  (cd "$src" && ./configure COMPILED_BY="rayprobe (scripts/povray.sh)" --disable-optimiz --disable-strip \
     --with-boost-thread=boost_thread \
     CXXFLAGS="-O2 -I$repo/include -I$repo/adapters/povray/include")
}

build() {
  configure_tree
  local src jobs=2; src=$(src_dir)
  # The machine may be shared: one job when others are building.
  if awk '{exit !($1 > 1.5)}' /proc/loadavg; then jobs=1; fi
  (cd "$src" && make -j"$jobs")
  ls -l "$src/unix/povray"
}

# Our hook lines and the anchors where they go. Each entry names a function by the pattern of its
# signature (a line of its own), and inside that function (up to the first "}" in column 0) a line
# by pattern; "open" means after the function's opening brace. Every pattern must match, or the
# tree is refused. The pristine files are kept as <file>.rayprobe-orig; patching always starts
# from them, so the step can be repeated.
patch_tree() {
  local src; src=$(src_dir)
  [ -n "$src" ] || { echo "povray.sh: no POV-Ray source under $work (run: $0 fetch)" >&2; exit 1; }
  /usr/bin/python3 - "$src" <<'PY'
import os, re, shutil, sys

src = sys.argv[1]
INCLUDE = '#include "rayprobe/povray/povray.hpp" // rayprobe hooks'

# (file, [(signature, [(where, anchor, lines, expect)])]); expect: 1 = exactly once, 2 = at least once.
def shoot(call, test):
    return ['RAYPROBE_POV_SHOOT(ray.Origin, ray.GetDirection(), %s, [&](ObjectPtr rp_o_) { Intersection rp_i_; '
            'if(!%s || !(rp_i_.Depth < bestisect.Depth)) return false; bestisect = rp_i_; return true; });' % (call, test)]
TEST = ['RAYPROBE_POV_TEST(rp_test_, object);']
MET = ['RAYPROBE_POV_MET(rp_test_, tmpDepth);']
BBOX_STEP = ['if(Node->Entries) RAYPROBE_POV_STEP_GENERIC(); else RAYPROBE_POV_STEP_LEAF(1);']
BSP_REFS = ('(nodes[inode].data == Node::Empty ? 0 : nodes[inode].data == Node::SingleObject ? 1 : '
            'nodes[inode].data == Node::DoubleObject ? 2 : nodes[inode].index)')
BBOX_CENSUS = ['if(sceneData->boundingSlabs != NULL) RAYPROBE_POV_CENSUS(rayprobe::census_of_tree('
               'static_cast<const BBOX_TREE *>(sceneData->boundingSlabs), '
               '[](const BBOX_TREE *n) { return n->Entries == 0; }, '
               '[](const BBOX_TREE *n, auto push) { for(int i = 0; i < n->Entries; i++) push(static_cast<const BBOX_TREE *>(n->Node[i])); }, '
               '[](const BBOX_TREE *) { return 1; }));']
BSP_CENSUS = ['if(rayprobe::enabled)',
              '{',
              '\trayprobe::census rp_census_;',
              '\tfor(size_t rp_i_ = 0; rp_i_ < nodes.size(); rp_i_++)',
              '\t{',
              '\t\tunsigned int inode = (unsigned int) rp_i_;',
              '\t\tif(nodes[inode].type == Node::Split) rp_census_.add_generic(); else rp_census_.add_elementary(%s);' % BSP_REFS,
              '\t}',
              '\tRAYPROBE_POV_CENSUS(rp_census_);',
              '}']

PATCHES = [
 ('source/backend/render/trace.cpp', [
   (r'^bool Trace::FindIntersection\(Intersection& bestisect, const Ray& ray\)$',
    [('open', None, shoot('FindIntersection(bestisect, ray)', 'FindIntersection(rp_o_, rp_i_, ray)'), 1)]),
   (r'^bool Trace::FindIntersection\(Intersection& bestisect, const Ray& ray, const RayObjectCondition& precondition, const RayObjectCondition& postcondition\)$',
    [('open', None, shoot('FindIntersection(bestisect, ray, precondition, postcondition)', 'FindIntersection(rp_o_, rp_i_, ray, postcondition)'), 1)]),
   (r'^bool Trace::FindIntersection\(ObjectPtr object, Intersection& isect, const Ray& ray, double closest\)$',
    [('open', None, TEST, 1), ('after', r'^\s*closest = tmpDepth;$', MET, 1)]),
   (r'^bool Trace::FindIntersection\(ObjectPtr object, Intersection& isect, const Ray& ray, const RayObjectCondition& postcondition, double closest\)$',
    [('open', None, TEST, 1), ('after', r'^\s*closest = tmpDepth;$', MET, 1)]),
   (r'^double Trace::TraceRay\(const Ray& ray, Colour& colour, COLC weight, TraceTicket& ticket, bool continuedRay, DBL maxDepth\)$',
    [('open', None, ['RAYPROBE_POV_TAKE_SPAWN(rp_kind_);'], 1),
     ('before', r'^\s*found = FindIntersection\(bestisect, ray, precond, postcond\);$',
      ['RAYPROBE_POV_NEXT_QUERY(rp_kind_, ticket.traceLevel);'], 1)]),
   (r'^void Trace::ComputeReflection\(',
    [('after', r'^\s*threadData->Stats\(\)\[Reflected_Rays_Traced\]\+\+;$', ['RAYPROBE_POV_SPAWN(reflected);'], 1)]),
   (r'^bool Trace::ComputeRefraction\(',
    [('after', r'^\s*threadData->Stats\(\)\[Transmitted_Rays_Traced\]\+\+;$', ['RAYPROBE_POV_SPAWN(refracted);'], 1)]),
   (r'^bool Trace::TraceRefractionRay\(',
    [('after', r'^\s*threadData->Stats\(\)\[Refracted_Rays_Traced\]\+\+;$', ['RAYPROBE_POV_SPAWN(refracted);'], 1)]),
   (r'^void Trace::TracePointLightShadowRay\(',
    [('before', r'^\s*if\(FindIntersection\(cacheObject, boundedIntersection, lightsourceray, lightsourcedepth - projectedDepth\) == true\)$',
      ['RAYPROBE_POV_ARM_TEST();'], 1),
     ('after', r'^\s*threadData->Stats\(\)\[Shadow_Cache_Hits\]\+\+;$',
      ['RAYPROBE_POV_CACHE_HIT(cacheObject, lightsourceray.Origin, lightsourceray.GetDirection(), ticket.traceLevel, '
       '[&](ObjectPtr rp_o_) { Intersection rp_i_; return FindIntersection(rp_o_, rp_i_, lightsourceray, lightsourcedepth - projectedDepth); });'], 1),
     ('before', r'^\s*foundIntersection = FindIntersection\(boundedIntersection, lightsourceray, precond, postcond\);$',
      ['RAYPROBE_POV_NEXT_QUERY(rayprobe::query_kind::shadow, ticket.traceLevel);'], 1)]),
 ]),
 ('source/backend/render/tracepixel.cpp', [
   (r'^void TracePixel::operator\(\)\(DBL x, DBL y, DBL width, DBL height, Colour& colour\)$',
    [('before', r'^\s*TraceRay\(ray, col, 1\.0, ticket, false, camera\.Max_Ray_Distance\);$', ['RAYPROBE_POV_SPAWN(primary);'], 1)]),
 ]),
 ('source/backend/scene/objects.cpp', [
   (r'^bool Find_Intersection\(Intersection \*isect, ObjectPtr object, const Ray& ray, TraceThreadData \*threadData\)$',
    [('open', None, TEST, 1), ('after', r'^\s*closest = tmpDepth;$', MET, 1)]),
   (r'^bool Find_Intersection\(Intersection \*isect, ObjectPtr object, const Ray& ray, const RayObjectCondition& postcondition, TraceThreadData \*threadData\)$',
    [('open', None, TEST, 1), ('after', r'^\s*closest = tmpDepth;$', MET, 1)]),
   (r'^bool Find_Intersection\(Intersection \*isect, ObjectPtr object, const Ray& ray, ObjectBase::BBoxDirection variant, const BBOX_VECT& origin, const BBOX_VECT& invdir, TraceThreadData \*threadData\)$',
    [('open', None, TEST, 1), ('after', r'^\s*closest = tmpDepth;$', MET, 1)]),
   (r'^bool Find_Intersection\(Intersection \*isect, ObjectPtr object, const Ray& ray, ObjectBase::BBoxDirection variant, const BBOX_VECT& origin, const BBOX_VECT& invdir, const RayObjectCondition& postcondition, TraceThreadData \*threadData\)$',
    [('open', None, TEST, 1), ('after', r'^\s*closest = tmpDepth;$', MET, 1)]),
 ]),
 ('source/backend/bounding/bbox.cpp', [
   (r'^bool Intersect_BBox_Tree\(PriorityQueue& pqueue, const BBOX_TREE \*Root, const Ray& ray, Intersection \*Best_Intersection, TraceThreadData \*Thread\)$',
    [('before', r'^\s*if\(Node->Entries\)$', BBOX_STEP, 1)]),
   (r'^bool Intersect_BBox_Tree\(PriorityQueue& pqueue, const BBOX_TREE \*Root, const Ray& ray, Intersection \*Best_Intersection, const RayObjectCondition& precondition, const RayObjectCondition& postcondition, TraceThreadData \*Thread\)$',
    [('before', r'^\s*if\(Node->Entries\)$', BBOX_STEP, 1)]),
 ]),
 ('source/backend/support/bsptree.cpp', [
   (r'^bool BSPTree::operator\(\)\(const Ray& ray, Intersect& isect, Mailbox& mailbox, double maxdist\)$',
    [('before', r'^\s*if\(nodes\[inode\]\.type == Node::Split\)$',
      ['if(nodes[inode].type == Node::Split) RAYPROBE_POV_STEP_GENERIC(); else RAYPROBE_POV_STEP_LEAF(%s);' % BSP_REFS], 1)]),
   (r'^void BSPTree::build\(const Progress& progress, const Objects& objects,$',
    [('after', r'^\s*nodes = tmpnodes;$', BSP_CENSUS, 1)]),
 ]),
 ('source/backend/bounding/boundingtask.cpp', [
   (r'^void BoundingTask::Run\(\)$',
    [('open', None, ['RAYPROBE_POV_BUILD(rp_build_, sceneData->objects, sceneData->boundingMethod);'], 1),
     ('after', r'^\s*sceneData->numberOfInfiniteObjects, numberOfLightSources\);$', BBOX_CENSUS, 1)]),
 ]),
 ('source/backend/scene/view.cpp', [
   (r'^void View::GetStatistics\(POVMS_Object& renderStats\)$',
    [('open', None, ['RAYPROBE_POV_RENDER_DONE();'], 1)]),
 ]),
 ('source/frontend/imageprocessing.cpp', [
   (r'^UCS2String ImageProcessing::WriteImage\(POVMS_Object& ropts, POVMSInt frame, int digits\)$',
    [('after', r'^\s*Image::Write\(imagetype, imagefile\.get\(\), image\.get\(\), wopts\);$',
      ['RAYPROBE_POV_WRITE_OUTPUT(UCS2toASCIIString(filename));'], 1)]),
 ]),
]

def refuse(msg):
    sys.stderr.write('povray.sh: source tree not recognised: %s\n' % msg)
    sys.exit(1)

version = os.path.join(src, 'source/backend/povray.h')
if not os.path.isfile(version) or '#define POV_RAY_VERSION "3.7.0.10"' not in open(version, encoding='latin-1').read():
    refuse('source/backend/povray.h does not define POV_RAY_VERSION "3.7.0.10"')

out = {}
added = 0
for rel, funcs in PATCHES:
    path = os.path.join(src, rel)
    orig = path + '.rayprobe-orig'
    if not os.path.isfile(orig if os.path.isfile(orig) else path):
        refuse('%s is missing' % rel)
    text = open(orig if os.path.isfile(orig) else path, encoding='latin-1').read()
    lines = text.split('\n')
    inserts = {}  # line index -> list of lines to insert before it
    def add(at, new, indent):
        global added
        inserts.setdefault(at, []).extend(indent + l + ' // rayprobe' for l in new)
        added += len(new)
    for sig, steps in funcs:
        hits = [i for i, l in enumerate(lines) if re.search(sig, l)]
        if len(hits) != 1:
            refuse('%s: %s signature /%s/' % (rel, 'no' if not hits else 'more than one', sig))
        start = hits[0]
        end = next((i for i in range(start + 1, len(lines)) if re.match(r'^}\s*$', lines[i])), None)
        brace = next((i for i in range(start + 1, len(lines)) if lines[i].strip() == '{'), None)
        if end is None or brace is None or brace > end:
            refuse('%s: no body after /%s/' % (rel, sig))
        for where, anchor, new, expect in steps:
            if where == 'open':
                add(brace + 1, new, '\t')
                continue
            found = [i for i in range(start, end) if re.search(anchor, lines[i])]
            if not found or (expect == 1 and len(found) != 1):
                refuse('%s: in /%s/: %s anchor /%s/' % (rel, sig, 'no' if not found else 'more than one', anchor))
            for i in found:
                indent = re.match(r'^\s*', lines[i]).group(0)
                add(i if where == 'before' else i + 1, new, indent)
    first_include = next((i for i, l in enumerate(lines) if l.startswith('#include')), None)
    if first_include is None:
        refuse('%s: no #include line' % rel)
    inserts.setdefault(first_include, []).insert(0, INCLUDE)
    added += 1
    result = []
    for i, l in enumerate(lines):
        result.extend(inserts.get(i, []))
        result.append(l)
    out[rel] = (path, orig, '\n'.join(result))

for rel, (path, orig, text) in out.items():
    if not os.path.isfile(orig):
        shutil.copy2(path, orig)
    old = open(path, encoding='latin-1').read()
    if old != text:
        open(path, 'w', encoding='latin-1').write(text)
print('povray.sh: %d hook lines in %d files' % (added, len(out)))
PY
}

# The `rayprobe` CLI that writes SPD scenes as POV-Ray SDL: $RAYPROBE_CLI, the repository's build,
# or one built here.
cli() {
  if [ -n "${RAYPROBE_CLI:-}" ]; then echo "$RAYPROBE_CLI"; return; fi
  if [ -x "$repo/build/examples/cli/rayprobe" ]; then echo "$repo/build/examples/cli/rayprobe"; return; fi
  cmake -S "$repo" -B "$work/cli-build" -DCMAKE_BUILD_TYPE=Release >&2
  cmake --build "$work/cli-build" --target rayprobe_cli -j1 >&2
  echo "$work/cli-build/examples/cli/rayprobe"
}

# Measures each scene with the bounding box tree (+BM1) and the BSP tree (+BM2) through
# `rayprobe measure`: every run of the protocol one povray process (+WT1, one render thread) —
# counted run, checked replay, a warm-up, then REPEATS timed runs and replays — each checked
# against the counted run (queries by kind, the image's pixels). TMIN_RSA by the per-call
# estimator (POV-Ray's queries cannot be re-tested after its render). SCENES (default: the ten
# SPD scenes at the paper's sizes), RES (default 512) and REPEATS (default 3) may be set.
measure() {
  local src pov out r=${RES:-512} k=${REPEATS:-3}; src=$(src_dir); pov="$src/unix/povray"
  [ -x "$pov" ] || { echo "povray.sh: no povray binary (run: $0 build)" >&2; exit 1; }
  out="$work/results"; mkdir -p "$out"
  local scenes=${SCENES:-"balls:4 gears:4 jacks:4 lattice:12 mount:6 rings:7 sombrero:2 teapot:12 tetra:6 tree:11"}
  local c; c=$(cli)
  : > "$out/runs.txt"
  for sc in $scenes; do
    local name=${sc%%:*} size=${sc##*:}
    "$c" scene "$name" --size "$size" -o "$out/$name.pov"
    for bm in 1 2; do
      local tag="$name-bm$bm" status=ok
      rm -f "$out/$tag.json"
      if ! (cd "$out" && RAYPROBE_POV_SCENE="$sc" "$c" measure --estimator per-call --repeats "$k" \
              --scene "$sc" --tp "povray-3.7.0.10 +W$r +H$r +WT1" --json "$tag.json" --markdown "$tag.md" -- \
              "$pov" -D +WT1 +W"$r" +H"$r" +BM$bm +FP +I"$name.pov" +O"$tag.ppm" > "$tag.log" 2>&1); then
        status="rayprobe measure failed (see $out/$tag.log)"
      fi
      echo "$sc $bm $tag $status" >> "$out/runs.txt"
      echo "povray.sh: $sc +BM$bm: $status" >&2
    done
  done
  /usr/bin/python3 - "$out" <<'PY'
import json, os, sys
out = sys.argv[1]
def fmt(v, k):
    if v is None: return 'undef'
    if k in ('N', 'NG', 'NE', 'NEE', 'NER', 'NRAYS'): return '%d' % v
    if k in ('TB', 'TR', 'TMIN_RSA'): return '%.3g' % v
    if k == 'rSI': return '%.3f' % v
    return '%.2f' % v
def spread(row, k):
    s = row.get(k + '_spread')
    if row.get(k) is None or not s: return fmt(row.get(k), k)
    return '%s (%s–%s)' % (fmt(row[k], k), fmt(s['min'], k), fmt(s['max'], k))
counts = ['N', 'NG', 'NE', 'NEE', 'NER', 'rITM', 'NTS', 'NETS', 'NEETS']
times = ['TB', 'TR', 'TMIN_RSA', 'YAPP', 'YRUN']
lines = ['| scene | RSA | ' + ' | '.join(counts) + ' | ' + ' | '.join(times) + ' | NRAYS | rSI |',
         '|' + ':---|' * 2 + '---:|' * (len(counts) + len(times) + 2)]
for l in open(os.path.join(out, 'runs.txt')):
    sc, bm, tag, status = l.rstrip('\n').split(' ', 3)
    path = os.path.join(out, tag + '.json')
    if status != 'ok' or not os.path.isfile(path):
        lines.append('| %s | +BM%s | %s |' % (sc, bm, status))
        continue
    row = json.load(open(path))['rows'][0]
    lines.append('| %s | %s | ' % (sc, row['rsa']) + ' | '.join(fmt(row.get(k), k) for k in counts) + ' | ' +
                 ' | '.join(spread(row, k) for k in times) + ' | %s | %s |' % (fmt(row.get('NRAYS'), 'NRAYS'), fmt(row.get('rSI'), 'rSI')))
open(os.path.join(out, 'table.md'), 'w').write('\n'.join(lines) + '\n')
print('\n'.join(lines))
PY
}

# Sourced (to reuse a step's function), the script runs no step.
[ "${BASH_SOURCE[0]}" = "$0" ] || return 0
for step in "${steps[@]}"; do
  case "$step" in
    fetch) fetch ;;
    patch) patch_tree ;;
    build) patch_tree; build ;;
    measure) measure ;;
    all) fetch; patch_tree; build; measure ;;
  esac
done
