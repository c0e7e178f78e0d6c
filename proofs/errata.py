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
# # Errata
#
# ## Eq. 3 as printed versus Fig. 1
# Eq. 3 prints $\lambda_{ij}=\arccos\big(\mathbf h_i\cdot(\mathbf q_i-\mathbf q_j)/
# \|\mathbf q_i-\mathbf q_j\|\big)$, the angle to the point *behind* $i$:
# $\lambda^{printed}=\pi-\lambda^{Fig.\,1}$. Under the printed reading two aircraft flying
# straight at each other are both "blind" and close at $2v$: Prop. 1 is refuted. Under Fig. 1's
# reading it is certified (`P1`).

# %%
import math

import matplotlib.pyplot as plt
import numpy as np

from fovca_verify import PaperLaw, Params
from fovca_verify.model.geometry import bearing
from fovca_verify.symbolic import evaluate, obligation
from fovca_verify.symbolic.errata import eq3_statement, head_on_state

params = Params()
print(eq3_statement())
entry = evaluate(obligation("E-eq3"))
print(entry.status, "-", entry.evidence)

# %%
q, theta, dest = head_on_state(params)
for mode in ("faithful", "printed"):
    lam = bearing(q, theta, mode)
    cmd = PaperLaw(bearing=mode)(q, theta, dest, params)
    print(f"{mode:8s}: bearings {np.degrees(lam[0, 1]):.1f}, {np.degrees(lam[1, 0]):.1f} deg;"
          f" v = {cmd.v}, u = {np.round(cmd.u, 3)}")

# %%
angles = np.linspace(0, 2 * math.pi, 361)
fig, ax = plt.subplots(figsize=(4, 4))
for mode, colour in (("faithful", "C2"), ("printed", "C3")):
    seen = []
    for ang in angles:
        qq = np.array([[0.0, 0.0, 0.0], [5 * math.cos(ang), 5 * math.sin(ang), 0.0]])
        seen.append(bearing(qq, np.zeros(2), mode)[0, 1] <= params.alpha_s)
    seen = np.array(seen)
    ax.scatter(np.cos(angles[seen]) * (1.1 if mode == "printed" else 1.0),
               np.sin(angles[seen]) * (1.1 if mode == "printed" else 1.0), s=4, c=colour,
               label=f"seen ({mode})")
ax.annotate("", xy=(0.6, 0), xytext=(0, 0), arrowprops=dict(arrowstyle="->"))
ax.text(0.62, 0.03, "heading")
ax.set_aspect("equal")
ax.legend(loc="lower left", fontsize=8)
ax.set_title("directions aircraft i senses (top view)")
plt.show()

# %% [markdown]
# ## Other errata found by the ledger
# - `P1-angles`: the ranges $\pi/2>\mu,\gamma$ of eqs. 17–18 fail on the blind set;
# - `P2-eq21`: $\pi$ instead of eq. 15's $2\pi$, and "<" where two aircraft give "=".

# %%
for identifier in ("P1-angles", "P2-eq21"):
    entry = evaluate(obligation(identifier))
    print(identifier, entry.status, "-", entry.evidence)
