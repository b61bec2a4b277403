#!/usr/bin/env python3
"""Checks that no #include in the sources reaches a layer above its own.

The layers, lowest first (a file may include headers of its own layer and of the layers
below it, never above):

  include/peakcast   public types and API
  src/core           lanes, vectors, opacity laws, JSON reading, interruption, memory budget
  src/dist           the MPI communicator (rank 0 of 1 without MPI)
  src/glsl_shared    the structs and pure functions compiled as both C++ and GLSL
  src/scene          camera, render options, the isosurface target
  src/volume         grids, analytic fields, samplers
  src/tf             transfer functions and their tables
  src/integrators    one file per mode, shading
  src/render         the march loop, skipping, the renderer
  src/dist           the MPI communicator and the slab cut of distributed renders
  data_gen           the synthetic generators (the scene loader finds them here)
  src/io             scene, volume and image files
  src/oracle         the isosurface-mesh and feature oracles
  gpu                the GLSL path's host
  eval/sweep, eval/conformance, eval/flip   the evaluation libraries
  src/cli            the command
  eval/bench, eval/peers, tests, python     programs on top of everything (python: the Python package)

Usage: scripts/check_layers.py [--root DIR]. Prints FILE:LINE: message per violation; exit 0
when there is none, 1 otherwise.
"""
import argparse
import os
import re
import sys

LAYERS = [
    ['include/peakcast'],
    ['src/core'],
    ['src/dist'],
    ['src/glsl_shared'],
    ['src/scene'],
    ['src/volume'],
    ['src/tf'],
    ['src/integrators'],
    ['src/render'],
    ['src/dist'],
    ['data_gen'],
    ['src/io'],
    ['src/oracle'],
    ['gpu'],
    ['eval/sweep', 'eval/conformance', 'eval/flip'],
    ['src/cli'],
    ['eval/bench', 'eval/peers', 'tests', 'python'],
]
INCLUDE_ROOTS = ['src', 'include', '.']
INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"')
SOURCE = ('.h', '.hpp', '.cpp', '.cc')


def layer_of(rel):
    best = None
    for rank, folders in enumerate(LAYERS):
        for folder in folders:
            if rel == folder or rel.startswith(folder + '/'):
                if best is None or len(folder) > len(best[1]):
                    best = (rank, folder)
    return best


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('--root', default=os.path.join(os.path.dirname(os.path.abspath(__file__)), '..'))
    args = ap.parse_args()
    root = os.path.abspath(args.root)
    problems = []
    checked = 0
    for top in ['include', 'src', 'data_gen', 'gpu', 'eval', 'tests', 'python']:
        for d, dirs, files in os.walk(os.path.join(root, top)):
            dirs[:] = [x for x in dirs if x not in ('corpus', 'regressions')]
            for name in files:
                if not name.endswith(SOURCE):
                    continue
                path = os.path.join(d, name)
                rel = os.path.relpath(path, root)
                mine = layer_of(rel)
                if mine is None:
                    problems.append(f'{rel}:1: not in any layer (add its folder to scripts/check_layers.py)')
                    continue
                checked += 1
                with open(path, encoding='utf-8', errors='replace') as f:
                    for no, line in enumerate(f, 1):
                        m = INCLUDE.match(line)
                        if not m:
                            continue
                        inc = m.group(1)
                        candidates = [os.path.join(d, inc)] + [os.path.join(root, r, inc) for r in INCLUDE_ROOTS]
                        target = next((os.path.normpath(c) for c in candidates if os.path.isfile(c)), None)
                        if target is None:
                            continue  # a generated or system header
                        theirs = layer_of(os.path.relpath(target, root))
                        if theirs is None:
                            continue
                        if theirs[0] > mine[0]:
                            problems.append(f'{rel}:{no}: includes "{inc}" ({theirs[1]}, a layer above {mine[1]})')
    for p in problems:
        print(p)
    print(f'check_layers: {checked} files, {len(problems)} problem(s)', file=sys.stderr)
    return 1 if problems else 0


if __name__ == '__main__':
    sys.exit(main())
