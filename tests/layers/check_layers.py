#!/usr/bin/env python3
"""The layers of rayprobe, checked: every header of a layer compiles on its own (-fsyntax-only)
and includes, directly or through others, only headers of its own layer, of the layers below it
and of the third-party libraries that layer may use; and no file includes a detail header of
another folder.

  check_layers.py --root SRC --cxx COMPILER [--layer NAME] [-I DIR ...]

Exits 1 naming each offending header and what it included."""
import argparse, os, re, subprocess, sys, tempfile
from concurrent.futures import ThreadPoolExecutor

# name: (folders or files under the source root, layers it may use, third-party libraries it may use)
LAYERS = {
    'probe': (['include/rayprobe/probe'], [], []),
    'method': (['include/rayprobe/method', 'include/rayprobe/rayprobe.hpp'], ['probe'], []),
    'scene': (['include/rayprobe/scene'], ['probe', 'method'], ['glm', 'tinygltf']),
    'testbed': (['include/rayprobe/rsa', 'include/rayprobe/tp'], ['probe', 'method', 'scene'],
                ['glm', 'stb']),
    'benchmark': (['include/rayprobe/benchmark'], ['probe', 'method'], ['benchmark', 'nlohmann']),
    'embree': (['adapters/embree/include'], ['probe', 'method', 'scene', 'testbed'],
               ['embree', 'glm']),
    'povray': (['adapters/povray/include'], ['probe', 'method'], []),
}
# Headers of one layer that need a library the rest of it does not (its own CMake target).
ONLY = {'tinygltf': ['include/rayprobe/scene/gltf.hpp', 'include/rayprobe/scene/detail/gltf_']}
THIRD_PARTY = [('glm', '/glm/'), ('benchmark', '/benchmark/'), ('nlohmann', '/nlohmann/'),
               ('tinygltf', 'tiny_gltf'), ('stb', '/stb/'), ('stb', 'stb_image'),
               ('embree', '/embree3/'), ('cli11', '/CLI/'), ('catch2', '/catch2/')]


def layer_of(rel):
    for name, (folders, _, _) in LAYERS.items():
        for f in folders:
            if rel == f or rel.startswith(f + '/'):
                return name
    return None


def headers(root, layer):
    out = []
    for f in LAYERS[layer][0]:
        p = os.path.join(root, f)
        if os.path.isfile(p):
            out.append(f)
            continue
        for d, _, names in os.walk(p):
            out += [os.path.relpath(os.path.join(d, n), root) for n in names if n.endswith('.hpp')]
    return sorted(out)


def check_header(root, cxx, incs, layer, rel):
    """Problems of one header: compile errors, and included files it may not use."""
    with tempfile.TemporaryDirectory() as tmp:
        dep = os.path.join(tmp, 'deps')
        cmd = [cxx, '-std=c++17', '-fsyntax-only', '-x', 'c++', '-MD', '-MF', dep]
        cmd += ['-I' + i for i in incs]
        cmd.append(os.path.join(root, rel))
        r = subprocess.run(cmd, capture_output=True, text=True)
        if r.returncode != 0:
            return [f'{rel}: does not compile on its own:\n' + r.stderr[:2000]]
        text = open(dep).read().replace('\\\n', ' ')
    files = text.split(':', 1)[1].split()
    allowed = set(LAYERS[layer][1]) | {layer}
    libs = set(LAYERS[layer][2])
    problems, seen_libs = [], set()
    for f in files:
        f = os.path.realpath(f)
        if f.startswith(os.path.realpath(root) + '/'):
            r_ = os.path.relpath(f, root)
            other = layer_of(r_)
            if other is not None and other not in allowed:
                problems.append(f'{rel} ({layer}) includes {r_} ({other})')
            continue
        for lib, mark in THIRD_PARTY:
            if mark in f:
                ok = lib in libs and all(not lib == k or any(rel.startswith(p) for p in v)
                                         for k, v in ONLY.items())
                if not ok and lib not in seen_libs:
                    seen_libs.add(lib)
                    problems.append(f'{rel} ({layer}) includes {f} ({lib})')
                break
    return problems


INCLUDE = re.compile(r'^\s*#\s*include\s*[<"]([^>"]+)[>"]', re.M)


def detail_problems(root):
    """Files that include a detail header of another folder (tests of a layer are exempt)."""
    problems = []
    for top in ['include', 'adapters', 'examples']:
        for d, _, names in os.walk(os.path.join(root, top)):
            for n in names:
                if not n.endswith(('.hpp', '.cpp', '.h')):
                    continue
                path = os.path.join(d, n)
                for inc in INCLUDE.findall(open(path, encoding='utf-8').read()):
                    if '/detail/' not in '/' + inc:
                        continue
                    target = os.path.normpath(os.path.join(d, inc))
                    if not os.path.exists(target):
                        target = next((os.path.join(b, inc) for b in
                                       [os.path.join(root, 'include')] +
                                       [os.path.join(root, 'adapters', a, 'include')
                                        for a in os.listdir(os.path.join(root, 'adapters'))]
                                       if os.path.exists(os.path.join(b, inc))), None)
                    if target is None:
                        continue
                    owner = os.path.dirname(target.split('/detail/')[0] + '/detail')
                    if not os.path.realpath(path).startswith(os.path.realpath(owner) + '/'):
                        problems.append(f'{os.path.relpath(path, root)} includes '
                                        f'{os.path.relpath(target, root)}, a detail of '
                                        f'{os.path.relpath(owner, root)}/')
    return problems


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('--root', required=True)
    ap.add_argument('--cxx', required=True)
    ap.add_argument('--layer', action='append', choices=sorted(LAYERS) + ['detail'])
    ap.add_argument('-I', dest='incs', action='append', default=[])
    ap.add_argument('--jobs', type=int, default=2)
    a = ap.parse_args()
    problems, count = [], 0
    for layer in a.layer or sorted(LAYERS) + ['detail']:
        if layer == 'detail':
            problems += detail_problems(a.root)
            continue
        hs = headers(a.root, layer)
        if not hs:
            problems.append(f'layer {layer}: no headers under {LAYERS[layer][0]}')
        incs = [os.path.join(a.root, 'include')] + a.incs
        incs += [os.path.join(a.root, f) for f in LAYERS[layer][0] if f.endswith('/include')]
        with ThreadPoolExecutor(a.jobs) as ex:
            for p in ex.map(lambda h: check_header(a.root, a.cxx, incs, layer, h), hs):
                problems += p
        count += len(hs)
        print(f'{layer}: {len(hs)} headers')
    for p in problems:
        print(p, file=sys.stderr)
    if problems:
        return 1
    print(f'{count} headers compile on their own and include only what their layer may')
    return 0


if __name__ == '__main__':
    sys.exit(main())
