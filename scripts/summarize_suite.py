#!/usr/bin/env python3
"""Per family, gradient source and spacing, the acceptance figures of a
`shrec suite --json` file: volumes with 0 degree errors, with more than 14,
with oriented angle distance under 30 degrees, and the validity counts
(inward: closed meshes whose enclosed volume is not positive). A second
table gives the same counts per family with both spacings together (not for
CT-like runs).
CT-like runs (gradient sources named like reliable-k7-ct1) are grouped by
noise level.

    python3 scripts/summarize_suite.py docs/benchmark/full-computed.json
"""
import json
import sys
from collections import defaultdict


def median(xs):
    xs = sorted(xs)
    return xs[len(xs) // 2]


def main(path):
    runs = json.load(open(path))["runs"]
    groups = defaultdict(list)
    for r in runs:
        spacing = "iso" if r["spacing"][2] == r["spacing"][0] else "aniso"
        source, _, noise = r["gradients"].partition("-ct")
        groups[(noise or "-", r["family"], source, spacing)].append(r)
    print(f"{'noise%':7}{'family':9}{'grad':13}{'sp':6}{'n':>3}{'deg0':>5}{'deg>14':>7}"
          f"{'degMed':>7}{'degMax':>7}{'ad<30':>6}{'adMed':>7}{'adMax':>7}{'fold':>5}"
          f"{'nonman':>7}{'open':>5}{'orient':>7}{'inward':>7}{'degen':>6}{'<1deg':>6}{'<4deg':>6}"
          f"{'grad s':>7}{'ext s':>7}")
    order = lambda k: (k[0], k[1], k[3] != "iso", k[2])
    for k in sorted(groups, key=order):
        ok = [r for r in groups[k] if r.get("error") is None]
        de = [r["degree_errors"] for r in ok]
        ad = [r["angle_distance_oriented_deg"] for r in ok]
        s = lambda f: sum(f(r) for r in ok)
        line = (f"{k[0]:7}{k[1]:9}{k[2]:13}{k[3]:6}{len(ok):3}{sum(x == 0 for x in de):5}"
                f"{sum(x > 14 for x in de):7}{median(de):7}{max(de):7}{sum(a < 30 for a in ad):6}"
                f"{median(ad):7.1f}{max(ad):7.1f}{s(lambda r: r['triangles_over_90_deg'] > 0):5}"
                f"{s(lambda r: r['non_manifold_edges'] + r['non_manifold_vertices']):7}"
                f"{s(lambda r: r['boundary_edges']):5}{s(lambda r: r['orientation_errors']):7}"
                f"{s(lambda r: (r.get('enclosed_volume') or 1.0) <= 0.0):7}"
                f"{s(lambda r: r['degenerate_triangles']):6}{s(lambda r: r['triangles_under_1_deg']):6}"
                f"{s(lambda r: r['triangles_under_4_deg']):6}"
                f"{median([r['gradient_seconds'] for r in ok]):7.3f}{median([r['extract_seconds'] for r in ok]):7.3f}")
        failed = len(groups[k]) - len(ok)
        print(line + (f"  {failed} failed" if failed else ""))
    families = defaultdict(list)
    for (noise, family, source, _), rs in groups.items():
        if noise == "-":
            families[(noise, family, source)] += [r for r in rs if r.get("error") is None]
    if not families:
        return
    print()
    print(f"{'noise%':7}{'family':9}{'grad':13}{'n':>4}{'deg0':>12}{'ad<30':>12}  (both spacings)")
    for k in sorted(families):
        ok = families[k]
        pct = lambda c: f"{c}/{len(ok)} {100 * c // len(ok):3}%"
        print(f"{k[0]:7}{k[1]:9}{k[2]:13}{len(ok):4}"
              f"{pct(sum(r['degree_errors'] == 0 for r in ok)):>12}"
              f"{pct(sum(r['angle_distance_oriented_deg'] < 30 for r in ok)):>12}")


if __name__ == "__main__":
    main(sys.argv[1])
