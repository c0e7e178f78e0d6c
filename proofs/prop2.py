# ---
# jupyter:
#   jupytext:
#     formats: ipynb,py:percent
#     text_representation:
#       extension: .py
#       format_name: percent
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %% [markdown]
# # Proposition 2 — aircraft that sense each other turn away
#
# All statements and checks live in `fovca_verify.symbolic.prop2`.
#
# **Eq. 20.** Each aircraft moves at most at $v_{max}=\sqrt{v_+^2+l_{max}^2}$, so a gap $2R$
# closes in at least $\Delta t=R/v_{max}$, and $d_{ij}(t)\le 2v_{max}(t_c-t)\le 2R$ on
# $[t_c-\Delta t,t_c]$.

# %%
import math

import matplotlib.pyplot as plt
import numpy as np

from fovca_verify import PaperLaw, Params, simulate_batch
from fovca_verify.symbolic import evaluate, ledger, obligation
from fovca_verify.symbolic.prop2 import turn_bound_expr, worst_case_encounters

params = Params()
print(evaluate(obligation("P2-eq20")).evidence)

# %% [markdown]
# **Eq. 21 vs eq. 15.** Eq. 15 commands $-2\pi v_{max}/d_{ij}$, eq. 21 prints
# $-\pi v_{max}/d_{ij}$, and its strict "<" is an equality for two aircraft. Corrected:
# $u_i\le -2\pi v_{max}/d_{ij}<0$.

# %%
print(evaluate(obligation("P2-eq21")).evidence)

# %% [markdown]
# **Eqs. 22–23 and the gain.** With $u=-k\pi v_{max}/d$ and $d\le2R$, the turn over $\Delta t$
# is at least $\int k\pi v_{max}/(2R)\,dt = k\pi/2$: $\pi$ needs $k\ge 2$, and the earlier
# work's $k=1$ gives half of it (the footnote is right). The integral is exact, but it assumes
# $\beta_a\beta_d=1$ on the whole interval, which the proof does not show (as $i$ turns, $j$
# can leave its field of view): `P2-integral` is informal through that step.

# %%
print("turn bound:", turn_bound_expr())
for identifier in ("P2-integral", "P2-gain"):
    entry = evaluate(obligation(identifier))
    print(identifier, entry.status, "-", entry.evidence)
ks = np.linspace(0, 3, 61)
plt.figure(figsize=(4.5, 3))
plt.plot(ks, ks * math.pi / 2)
plt.axhline(math.pi, color="C3", ls="--", label="pi")
plt.axvline(1, color="0.6", lw=0.8)
plt.xlabel("k")
plt.ylabel("turn bound [rad]")
plt.legend()
plt.show()

# %% [markdown]
# **Eq. 24** (the vertical command points from $j$ to $i$ when $\beta_a\beta_d=1$) holds for
# two aircraft only: with $k$ sensed above $i$ at gap $g_k$ and $j$ below at $g_j > g_k$,
# $K_z z_t (z_i - z_j) = K_z K_{avoid} (1/g_j^2 - 1/g_k^2) D_j < 0$ (`P2-eq24-N`). And
# **eqs. 27–28** (the limit is right; setting the length $R$ equal to the angle
# $\pi/2-\phi$ is not a formal step).

# %%
for identifier in ("P2-eq24", "P2-eq24-N", "P2-limit"):
    entry = evaluate(obligation(identifier))
    print(identifier, entry.status, "-", entry.evidence)

# %% [markdown]
# ## "More than half a turn, thus moving away" — informal; the numerical evidence
# A turn of $\pi$ does not by itself make the range grow. We run the worst encounters we know
# (head-on, started as close as a gap of 0.5, with tiny offsets) in closed loop.

# %%
entry = evaluate(obligation("P2-turn-away"))
print(entry.status, "-", entry.evidence)
q0, theta0, dest, labels = worst_case_encounters(params)
gaps = {k: simulate_batch(q0, theta0, dest, 1200, params.replace(k_yaw=k), PaperLaw()).min_gap
        for k in (2.0, 1.0)}
start = np.array([lab[0] for lab in labels]) - 2 * params.r
plt.figure(figsize=(5, 3.2))
for k, g in gaps.items():
    plt.scatter(start, g, s=8, label=f"k = {k:g}")
plt.axhline(0, color="C3", ls="--")
plt.xscale("log")
plt.xlabel("initial gap")
plt.ylabel("min gap in run")
plt.legend()
plt.show()

# %% [markdown]
# ## The informal steps of Prop. 2's proof
# Every step is its own sub-obligation; a statement's status is the weakest link of its steps
# and of what it rests on, computed by `fovca_verify.symbolic.obligation.weakest_link`. The
# steps of Prop. 2 that are prose, not formal consequences. Each is a statement about runs,
# written as an STL spec and attacked by the falsifier on the paper's law
# (`fovca_verify/symbolic/prop2/searched.py`); the step stays informal and says what the
# search found: `refuted by witness W` (a replayable counterexample file) or `not refuted in N
# simulations (spec S)`.

# %%
informal = [(e.id, s) for e in ledger() if e.id.startswith("P2")
            for s in e.steps if s.status == "informal"]  # fmt: skip
for identifier, step in informal:
    print(f"{identifier}/{step.name}: {step.text}")
print(len(informal), "informal steps")
