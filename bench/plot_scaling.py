#!/usr/bin/env python3
"""Draws bench/figures/cost-vs-particles.svg from bench/scaling.csv (the table "Cost and memory
against the particle count" of bench/README.md; 50 000 is the middle of its three runs): cost per
particle-step and memory per particle against the particle count, log-scaled along x. Plain SVG,
no plotting library. Usage: bench/plot_scaling.py"""
import csv
import math
import pathlib

here = pathlib.Path(__file__).resolve().parent
rows = list(csv.DictReader(open(here / "scaling.csv")))
width, height, left, right, top, bottom = 640, 360, 70, 70, 30, 50
x_min, x_max = 3, 6
cost_max, memory_max = 250, 1000


def x_of(particles):
    return left + (math.log10(particles) - x_min) / (x_max - x_min) * (width - left - right)


def y_of(value, top_value):
    return height - bottom - value / top_value * (height - top - bottom)


parts = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" '
         f'font-family="sans-serif" font-size="12">',
         f'<rect width="{width}" height="{height}" fill="white"/>',
         f'<line x1="{left}" y1="{height - bottom}" x2="{width - right}" y2="{height - bottom}" stroke="black"/>',
         f'<line x1="{left}" y1="{top}" x2="{left}" y2="{height - bottom}" stroke="black"/>',
         f'<line x1="{width - right}" y1="{top}" x2="{width - right}" y2="{height - bottom}" stroke="black"/>']
for exponent in range(x_min, x_max + 1):
    x = x_of(10 ** exponent)
    parts.append(f'<line x1="{x}" y1="{height - bottom}" x2="{x}" y2="{height - bottom + 5}" stroke="black"/>')
    parts.append(f'<text x="{x}" y="{height - bottom + 18}" text-anchor="middle">10^{exponent}</text>')
for value in range(0, cost_max + 1, 50):
    y = y_of(value, cost_max)
    parts.append(f'<text x="{left - 8}" y="{y + 4}" text-anchor="end" fill="#1f4e9c">{value}</text>')
for value in range(0, memory_max + 1, 200):
    y = y_of(value, memory_max)
    parts.append(f'<text x="{width - right + 8}" y="{y + 4}" fill="#b5462b">{value}</text>')
parts.append(f'<text x="{(left + width - right) / 2}" y="{height - 12}" text-anchor="middle">particles</text>')
parts.append(f'<text x="18" y="{(top + height - bottom) / 2}" text-anchor="middle" fill="#1f4e9c" '
             f'transform="rotate(-90 18 {(top + height - bottom) / 2})">ns per particle-step (one thread)</text>')
parts.append(f'<text x="{width - 14}" y="{(top + height - bottom) / 2}" text-anchor="middle" fill="#b5462b" '
             f'transform="rotate(90 {width - 14} {(top + height - bottom) / 2})">bytes per particle</text>')
for column, top_value, colour in (("ns_per_particle_step", cost_max, "#1f4e9c"),
                                  ("bytes_per_particle", memory_max, "#b5462b")):
    points = [(x_of(float(r["particles"])), y_of(float(r[column]), top_value))
              for r in rows if r[column]]
    parts.append('<polyline fill="none" stroke="{}" stroke-width="2" points="{}"/>'.format(
        colour, " ".join(f"{x:.1f},{y:.1f}" for x, y in points)))
    parts.extend(f'<circle cx="{x:.1f}" cy="{y:.1f}" r="4" fill="{colour}"/>' for x, y in points)
parts.append("</svg>")
(here / "figures").mkdir(exist_ok=True)
(here / "figures" / "cost-vs-particles.svg").write_text("\n".join(parts) + "\n")
