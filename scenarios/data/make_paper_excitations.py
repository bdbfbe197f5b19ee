#!/usr/bin/env python3
"""Writes paper_excitations.csv: the muscle excitations of the paper's experiment
(Ibarra, Moussa, Lauber, ACC 2024, Fig. 3, which gives them only as a plot), for the
arm26 plant's six muscles over 0..20 s.

The shapes follow the figure's spirit: smooth curves in [0, 1], the elbow flexors
(BIClong, BICshort, BRA) and the extensors (TRIlong, TRIlat, TRImed) alternating, each
group on a low tone between bursts. The bursts roughly accompany the desired motion
th_d = 1.57 sin(t + 1.5 pi) + 1.5 (flexors while th_d rises, extensors while it falls)
but with growing strength, a lag and a different rhythm, so the human alone moves the
elbow without following th_d: what Fig. 4 shows.

    python3 scenarios/data/make_paper_excitations.py   # rewrites the CSV beside it

Columns: time (s), then one excitation per muscle in arm26's file order. Rows every
10 ms; the orchestrator interpolates linearly between them.
"""

import math
import pathlib

MUSCLES = ["TRIlong", "TRIlat", "TRImed", "BIClong", "BICshort", "BRA"]
STOP, DT = 20.0, 0.01
# Resting tone and burst height of each group. Chosen by trial on the arm26 plant so
# that the human alone moves the elbow between about 0.3 and 2.3 rad (mostly inside the
# nominal range 0..2.269 rad): stronger extensor bursts drive the free forearm through
# full extension into hyperextension, stronger flexor bursts against the elbow's
# flexion end.
FLEX_TONE, FLEX_GAIN = 0.06, 0.14
EXT_TONE, EXT_GAIN = 0.03, 0.04


def smooth_burst(x):
    """0 for x <= 0, 1 for x >= 1, C1-smooth in between (smoothstep)."""
    x = min(max(x, 0.0), 1.0)
    return x * x * (3.0 - 2.0 * x)


def envelope(t):
    """Slowly rising effort: 0.55 at the start, 1 from t = 12 s."""
    return 0.55 + 0.45 * smooth_burst(t / 12.0)


def excitations(t):
    # Phase of th_d's velocity 1.57 sin(t), delayed by 0.6 s: the human reacts late.
    s = math.sin(t - 0.6)
    flex = max(s, 0.0) ** 2
    ext = max(-s, 0.0) ** 2
    # A slower second rhythm (period 9 s) modulates the flexors: the human tires and
    # recovers, which th_d knows nothing about.
    tire = 0.75 + 0.25 * math.cos(2.0 * math.pi * t / 9.0)
    e = envelope(t)
    u_bic = FLEX_TONE + FLEX_GAIN * e * tire * flex
    u_bra = FLEX_TONE + 0.75 * FLEX_GAIN * e * tire * flex
    u_tri = EXT_TONE + EXT_GAIN * e * ext
    # The three heads of each group differ a little, as in Fig. 3.
    u = [u_tri, 0.9 * u_tri, 0.8 * u_tri, u_bic, 0.9 * u_bic, u_bra]
    assert all(0.0 <= x <= 1.0 for x in u)
    return u


def main():
    out = pathlib.Path(__file__).resolve().parent / "paper_excitations.csv"
    n = int(round(STOP / DT))
    with open(out, "w") as f:
        f.write("time," + ",".join(MUSCLES) + "\n")
        for k in range(n + 1):
            t = k * DT
            f.write(f"{t:.2f}," + ",".join(f"{x:.6f}" for x in excitations(t)) + "\n")
    print(f"wrote {out} ({n + 1} rows)")


if __name__ == "__main__":
    main()
