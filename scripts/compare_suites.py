#!/usr/bin/env python3
"""Compare two `shrec suite` JSON files run for run.

Every field but the times is compared; floats count as equal within 1e-9
relative (sums over triangles change in their last digits when the
triangle order changes). Prints each run that differs, then the counts.

    python3 scripts/compare_suites.py OLD.json NEW.json
"""
import json
import sys


def key(run):
    return (run['family'], run['seed'], tuple(run['spacing']), run['method'], run['gradients'])


def main(old_path, new_path):
    old = {key(r): r for r in json.load(open(old_path))['runs']}
    new = {key(r): r for r in json.load(open(new_path))['runs']}
    print(f'{len(old)} runs in {old_path}, {len(new)} in {new_path}')
    equal = last_digits = 0
    for k, a in old.items():
        b = new.get(k)
        if b is None:
            print('missing', k)
            continue
        differ = []
        for field, v in a.items():
            if field.endswith('seconds'):
                continue
            w = b.get(field)
            if isinstance(v, float) and isinstance(w, float):
                if v != w:
                    if abs(v - w) > 1e-9 * max(1.0, abs(v)):
                        differ.append((field, v, w))
                    else:
                        last_digits += 1
            elif v != w:
                differ.append((field, v, w))
        if differ:
            print(k, differ[:4])
        else:
            equal += 1
    print(f'equal runs {equal}; float fields differing in the last digits only: {last_digits}')
    return 0 if equal == len(old) == len(new) else 1


if __name__ == '__main__':
    sys.exit(main(sys.argv[1], sys.argv[2]))
