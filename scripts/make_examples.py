#!/usr/bin/env python3
"""Writes the example sketches in examples/ as a person would draw them with a mouse over the
front view of the built-in mannequin (default proportions, T-pose, 1.70 m): uneven point spacing,
about a millimetre of hand jitter, corners overshot or rounded, stroke ends a few millimetres off
the previous end. Deterministic (fixed seed per example), so rerunning gives the same files.

Usage: python3 scripts/make_examples.py [OUT_DIR]   (default: examples/)
"""
import json
import math
import os
import random
import sys


def draw(rng, points, spacing=(0.003, 0.009), jitter=0.0012, round_corners=0.0):
    """A hand-drawn polyline through the given control points.

    round_corners > 0 cuts each interior corner by that distance (a corner the detector may miss).
    """
    control = [points[0]]
    for i in range(1, len(points) - 1):
        p, q, r = points[i - 1], points[i], points[i + 1]
        if round_corners > 0:
            a = lerp_towards(q, p, round_corners)
            b = lerp_towards(q, r, round_corners)
            for t in (0.0, 0.25, 0.5, 0.75, 1.0):  # quadratic Bezier a-q-b
                control.append(bezier(a, q, b, t))
        else:
            control.append(q)
    control.append(points[-1])
    out = []
    drift = [0.0, 0.0]
    for a, b in zip(control, control[1:]):
        length = math.dist(a, b)
        t = 0.0
        while t < length:
            f = t / length
            drift = [0.7 * drift[0] + rng.gauss(0, jitter * 0.5), 0.7 * drift[1] + rng.gauss(0, jitter * 0.5)]
            out.append([a[0] + (b[0] - a[0]) * f + drift[0], a[1] + (b[1] - a[1]) * f + drift[1]])
            t += rng.uniform(*spacing)
    out.append([points[-1][0] + rng.gauss(0, jitter * 0.5), points[-1][1] + rng.gauss(0, jitter * 0.5)])
    return [[round(x, 5), round(y, 5)] for x, y in out]


def lerp_towards(q, p, d):
    length = math.dist(p, q)
    f = min(d / length, 0.45)
    return (q[0] + (p[0] - q[0]) * f, q[1] + (p[1] - q[1]) * f)


def bezier(a, q, b, t):
    s = 1 - t
    return (s * s * a[0] + 2 * s * t * q[0] + t * t * b[0], s * s * a[1] + 2 * s * t * q[1] + t * t * b[1])


def near(rng, p, off=0.003):
    """Where a hand starts a stroke meant to begin at p: a few millimetres off."""
    angle = rng.uniform(0, 2 * math.pi)
    r = rng.uniform(0.0, off)
    return (p[0] + r * math.cos(angle), p[1] + r * math.sin(angle))


def mirror(points):
    return [(-x, y) for x, y in reversed(points)]


def sketch(name, front, back=None, description=""):
    doc = {"format": "garmentsketch-sketch", "version": 1, "name": name, "units": "m",
           "front": {"strokes": front}}
    if back is not None:
        doc["back"] = {"strokes": back}
    return doc, description


def skirt_vee(rng, round_corners=0.0):
    waist_l, waist_r = (-0.15, 1.05), (0.15, 1.05)
    hem_l, hem_r, vee = (-0.30, 0.46), (0.30, 0.46), (0.0, 0.37)
    strokes = [
        draw(rng, [waist_l, (0.0, 1.035), waist_r]),  # waistband, over the body: a border
        draw(rng, [near(rng, waist_l), (-0.185, 0.86), hem_l, vee], round_corners=round_corners),
        draw(rng, [near(rng, vee), hem_r, (0.185, 0.86), near(rng, waist_r)], round_corners=round_corners),
    ]
    return strokes


def skirt_added_corners(rng):
    """Figure 3: the bottom corners are drawn round, so the detector misses them; the user adds
    them with two short ticks across the outline."""
    rounding = 0.06
    strokes = skirt_vee(rng, round_corners=rounding)
    for corner, before, after in (((-0.30, 0.46), (-0.185, 0.86), (0.0, 0.37)),
                                  ((0.30, 0.46), (0.0, 0.37), (0.185, 0.86))):
        # a 3 cm tick from outside the rounded corner inwards, through the curve's midpoint
        a = lerp_towards(corner, before, rounding)
        b = lerp_towards(corner, after, rounding)
        mid = bezier(a, corner, b, 0.5)
        dx, dy = mid[0] - corner[0], mid[1] - corner[1]
        n = math.hypot(dx, dy)
        dx, dy = dx / n, dy / n
        start = (mid[0] - 0.015 * dx, mid[1] - 0.015 * dy)
        end = (mid[0] + 0.015 * dx, mid[1] + 0.015 * dy)
        strokes.append(draw(rng, [start, end], spacing=(0.002, 0.004), jitter=0.0006))
    return strokes


def pullover(rng):
    neck_l, neck_r = (-0.075, 1.43), (0.075, 1.43)
    right_side = [neck_r, (0.20, 1.435), (0.45, 1.43), (0.68, 1.425),      # sleeve top (silhouette)
                  (0.68, 1.30),                                            # cuff (border)
                  (0.40, 1.305), (0.20, 1.255),                            # sleeve underside
                  (0.185, 1.05), (0.20, 0.82)]                             # side seam
    hem = [(0.20, 0.82), (0.0, 0.81), (-0.20, 0.82)]
    strokes = [
        draw(rng, [neck_l, (0.0, 1.385), neck_r]),                         # neckline (border)
        draw(rng, [near(rng, neck_r)] + right_side[1:]),
        draw(rng, [near(rng, hem[0])] + hem[1:]),
        draw(rng, [near(rng, (-0.20, 0.82))] + mirror(right_side)[1:-1] + [near(rng, neck_l)]),
    ]
    # The back neckline is higher: redrawn in the back view.
    back = [draw(rng, [neck_l, (0.0, 1.425), neck_r])]
    return strokes, back


def robe(rng):
    neck_l, neck_r = (-0.08, 1.43), (0.08, 1.43)
    right_side = [neck_r, (0.22, 1.44), (0.50, 1.44), (0.62, 1.45),
                  (0.62, 1.24), (0.40, 1.27), (0.21, 1.22),
                  (0.20, 0.90), (0.27, 0.12)]
    strokes = [
        draw(rng, [neck_l, (-0.02, 1.33), (0.0, 1.32), (0.02, 1.33), neck_r]),
        draw(rng, [near(rng, neck_r)] + right_side[1:]),
        draw(rng, [near(rng, (0.27, 0.12)), (0.0, 0.115), (-0.27, 0.12)]),  # hem, over the feet
        draw(rng, [near(rng, (-0.27, 0.12))] + mirror(right_side)[1:-1] + [near(rng, neck_l)]),
    ]
    return strokes


def poncho(rng):
    neck_l, neck_r = (-0.075, 1.44), (0.075, 1.44)
    strokes = [
        draw(rng, [neck_l, (0.0, 1.40), neck_r]),
        draw(rng, [near(rng, neck_r), (0.30, 1.445), (0.52, 1.44), (0.52, 1.06)]),  # over the arm
        draw(rng, [near(rng, (0.52, 1.06)), (0.0, 0.80), (-0.52, 1.06)]),          # pointed hem
        draw(rng, [near(rng, (-0.52, 1.06)), (-0.52, 1.44), (-0.30, 1.445), near(rng, neck_l)]),
    ]
    return strokes


def scarf(rng):
    """A band worn over the left shoulder, falling to the right hip, its end hanging past it."""
    a, b = (0.09, 1.45), (0.19, 1.41)          # over the left shoulder
    c, d = (-0.24, 0.93), (-0.30, 0.99)        # the end, past the right hip
    strokes = [
        draw(rng, [a, b, (0.05, 1.20), (-0.14, 0.98), c]),
        draw(rng, [near(rng, c), d]),
        draw(rng, [near(rng, d), (-0.12, 1.06), (0.00, 1.30), near(rng, a)]),
    ]
    return strokes


def trousers(rng):
    waist_l, waist_r = (-0.16, 1.00), (0.16, 1.00)
    left = [waist_l, (-0.215, 0.80), (-0.22, 0.11),     # outer side
            (-0.025, 0.11),                             # hem over the foot
            (-0.012, 0.72)]                             # inner leg, in the gap between the legs
    strokes = [
        draw(rng, [waist_l, (0.0, 0.99), waist_r]),
        draw(rng, [near(rng, waist_l)] + left[1:] + [(0.0, 0.735)]),
        draw(rng, [near(rng, (0.0, 0.735))] + mirror(left)[:-1] + [near(rng, waist_r)]),
    ]
    return strokes


def dress(rng):
    top_l, top_r = (-0.175, 1.29), (0.175, 1.29)
    right = [top_r, (0.15, 1.07), (0.19, 0.85), (0.31, 0.44)]
    strokes = [
        draw(rng, [top_l, (0.0, 1.30), top_r]),                      # strapless top (border)
        draw(rng, [near(rng, top_r)] + right[1:]),
        draw(rng, [near(rng, right[-1]), (0.0, 0.43), (-0.31, 0.44)]),  # hem
        draw(rng, [near(rng, (-0.31, 0.44))] + mirror(right)[1:-1] + [near(rng, top_l)]),
    ]
    return strokes


def main():
    out_dir = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..", "examples")
    os.makedirs(out_dir, exist_ok=True)
    examples = {}
    examples["skirt"] = sketch("skirt", skirt_vee(random.Random(1)))
    examples["skirt_added_corners"] = sketch("skirt_added_corners", skirt_added_corners(random.Random(2)))
    front, back = pullover(random.Random(3))
    examples["pullover"] = sketch("pullover", front, back)
    examples["robe"] = sketch("robe", robe(random.Random(4)))
    examples["poncho"] = sketch("poncho", poncho(random.Random(5)))
    examples["scarf"] = sketch("scarf", scarf(random.Random(6)))
    examples["trousers"] = sketch("trousers", trousers(random.Random(7)))
    examples["dress"] = sketch("dress", dress(random.Random(8)))
    for name, (doc, _) in examples.items():
        path = os.path.join(out_dir, name + ".json")
        with open(path, "w") as f:
            f.write("{\n")
            head = {k: v for k, v in doc.items() if k not in ("front", "back")}
            for k, v in head.items():
                f.write(f'  {json.dumps(k)}: {json.dumps(v)},\n')
            views = [k for k in ("front", "back") if k in doc]
            for vi, view in enumerate(views):
                f.write(f'  "{view}": {{"strokes": [\n')
                strokes = doc[view]["strokes"]
                for si, s in enumerate(strokes):
                    f.write("    " + json.dumps(s, separators=(",", ":")) + ("," if si + 1 < len(strokes) else "") + "\n")
                f.write("  ]}" + ("," if vi + 1 < len(views) else "") + "\n")
            f.write("}\n")
        print("wrote", path)


if __name__ == "__main__":
    main()
