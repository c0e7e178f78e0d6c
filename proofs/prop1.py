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
# # Proposition 1 — mutually blind aircraft do not close their range
#
# Every number below comes from `fovca_verify.symbolic.prop1`; no formula is copied here.
#
# **Setting (Fig. 2).** Let $\mathbf n$ be the unit vector from $j$ to $i$,
# $\mathbf h_i=[\cos\theta_i,\sin\theta_i,0]$ and $c=\mathbf h_i\cdot\mathbf n$. With the
# bearing of Fig. 1, $\lambda_{ij}=\angle(\mathbf h_i,-\mathbf n)$, so $i$ is blind to $j$ iff
# $c> s:=\sin a$, $a=\alpha_s-\pi/2$: the camera direction lies in a cone about $\mathbf n$
# of aperture $\pi-2(\alpha_s-\pi/2)$ (obligation `L-cone`).

# %%
import math

import matplotlib.pyplot as plt
import numpy as np

from fovca_verify import Params
from fovca_verify.symbolic import evaluate, ledger, obligation
from fovca_verify.symbolic.prop1 import (
    contribution_expr,
    infimum_per_speed,
    margin_expr,
    p1_instance,
    phi_expr,
    rho_boundary,
)

params = Params()
a = params.alpha_s - math.pi / 2
print(evaluate(obligation("L-cone")).evidence)

# %% [markdown]
# **Figure: the blind cone and the velocity projections (Fig. 2b).** In the plane spanned by
# $\mathbf n$ (horizontal here) and the vertical, the blind camera directions form the grey
# cone of half-angle $\pi-\alpha_s$ about $\mathbf n$. The horizontal velocity $v\mathbf h$
# projects onto $\mathbf n$ as $v c$; the vertical command $l\in[-l_{sat},l_{sat}]$ projects
# as $l\,n_z$.

# %%
half = math.pi - params.alpha_s
fig, ax = plt.subplots(figsize=(5, 4))
ax.fill([0, 2 * math.cos(half), 2 * math.cos(half)], [0, 2 * math.sin(half), -2 * math.sin(half)],
        color="0.85", label="blind cone about n")
ax.annotate("", xy=(1.8, 0), xytext=(0, 0), arrowprops=dict(arrowstyle="->"))
ax.text(1.82, 0.03, "n")
# worst case: heading on the cone's edge, vertical command pointing at j
e = math.pi / 2 - a  # elevation of n relative to a horizontal heading on the cone edge
h = np.array([math.cos(half), math.sin(half)])
ax.annotate("", xy=h * params.v_plus * 2, xytext=(0, 0),
            arrowprops=dict(arrowstyle="->", color="C0"))
ax.text(*(h * params.v_plus * 2 + 0.03), "v h (heading)", color="C0")
lz = params.l_sat(params.v_plus) * 2
vz = np.array([-math.sin(half), math.cos(half)]) * -lz
ax.annotate("", xy=vz, xytext=(0, 0), arrowprops=dict(arrowstyle="->", color="C3"))
ax.text(*(vz + 0.03), "l z (worst)", color="C3")
ax.set_aspect("equal")
ax.set_xlim(-0.6, 2.1)
ax.set_ylim(-1.0, 1.0)
ax.legend(loc="lower right")
ax.set_title("Fig. 2b in the frame of n (lengths x2)")
plt.show()

# %% [markdown]
# ## Eqs. 16–19 as printed
# (17) $\|v_{h,n}\| = v\sin\mu \ge v\sin a$; (18) $\|v_{z,n}\|=|l|\cos\gamma<|l|\le l_{sat}$;
# (19) $v\sin a > v\sin(a-\rho)$. The chain is valid for $0<\rho<a$, but the printed ranges
# $\pi/2>\mu,\gamma$ fail (erratum `P1-angles`) and the chain is loose: it throws away
# $\cos\gamma\le\cos a$. The corrected ranges $\mu,\gamma\in(a,\pi/2]$ are sympy steps
# (`P1-angles/corrected`, which `P1-chain` rests on); 2000 random directions only cross-check
# them.

# %%
for identifier in ("P1-chain", "P1-angles"):
    entry = evaluate(obligation(identifier))
    print(identifier, entry.status, "-", entry.evidence)
    for step in entry.steps:
        print(f"  {identifier}/{step.name}: {step.status}{'' if step.rests else ' (cross-check)'}")

# %% [markdown]
# ## The exact infimum
# $i$'s share of the range rate is $v\cos e\cos az+l\sin e$; with $|n_z|\le\sqrt{1-c^2}$ the
# worst vertical command gives $\varphi(c)=vc-L\sqrt{1-c^2}$, convex and increasing for
# $c\ge0$, so
# $$m^*=\inf_{\text{blind}} \mathbf n\cdot\dot{\mathbf q}_i = v\sin a - L\cos a ,$$
# not attained. Prop. 1 holds iff $L\le v\tan a$.

# %%
print("share  =", contribution_expr())
print("phi(c) =", phi_expr())
print("m*     =", margin_expr())
print(evaluate(obligation("P1-reduction")).evidence)
print(evaluate(obligation("P1")).evidence)

# %% [markdown]
# ## From the law to the certificate
# `P1` and `P1-N` are certified by a checked certificate of
# $c+\lambda\sigma\sin e>0$ on the closure of the blind set. The step from the law to that
# function is the obligation `P1-model`, one sympy sub-step per equation: eqs. (8)–(9) give
# every weight $\beta_a\beta_d$ of the blind pair $0$; eq. (11) gives $v=v_+$ (two aircraft)
# or $v\in[v_-,v_+]$ ($N\ge3$); eqs. (12), (14) give $l/v=\lambda\sigma$, $|\lambda|\le1$,
# $\sigma$ independent of $v$, and $l=0$ without vertical drive (eq. 6); eq. (1) gives
# $\mathbf n\cdot\dot{\mathbf q}_i/v=c+\lambda\sigma\sin e$; the blind set lies in the
# certificate's domain (resting on `L-cone/bearing`). The controller, sampled on blind states
# of two and three aircraft, is a cross-check: it can only lower the status. The status of
# `P1` is the weakest link of its certificate and `P1-model`.

# %%
for identifier in ("P1-model", "P1", "P1-N", "P1-closed-form"):
    entry = evaluate(obligation(identifier))
    print(identifier, entry.status, "- rests on", entry.rests_on)
    for step in entry.steps:
        print(f"  {identifier}/{step.name}: {step.status}{'' if step.rests else ' (cross-check)'}")

# %% [markdown]
# ## Where Prop. 1 stops being true
# $m^*(\rho)=v(\sin a-\sin(a-\rho)\cos a)$ vanishes at $\rho^*=a-\arcsin(\tan a)$: the
# paper's $\rho>0$ is **not** tight. For $\alpha_s\ge 135^\circ$ every $\rho$ works; for
# $\rho\ge0$ the condition $\alpha_s>\pi/2$ is tight.

# %%
low, high = rho_boundary(params.alpha_s)
print(f"rho* = {low:.12g} rad = {math.degrees(low):.6g} deg")
for offset in (1e-6, -1e-6):
    ev = p1_instance(params.replace(rho=low + offset))
    print(f"rho* {offset:+g}: {ev.status} - {ev.summary}")
print(evaluate(obligation("P1-alpha")).evidence)

# %%
alphas = np.radians(np.linspace(91, 134.9, 200))
stars = [math.degrees(rho_boundary(x)[0]) for x in alphas]
rhos = np.radians(np.linspace(-10, 10, 201))
margins = [infimum_per_speed(params.replace(rho=float(x))) for x in rhos]
fig, (left, right) = plt.subplots(1, 2, figsize=(10, 3.5))
left.plot(np.degrees(alphas), stars)
left.axhline(0, color="0.5", lw=0.8)
left.set_xlabel("alpha_s [deg]")
left.set_ylabel("rho* [deg]")
left.set_title("P1 holds above the curve (and rho > 0 is the paper's)")
right.plot(np.degrees(rhos), margins)
right.axhline(0, color="0.5", lw=0.8)
right.axvline(math.degrees(low), color="C3", ls="--", label="rho*")
right.set_xlabel("rho [deg] (alpha_s = 110 deg)")
right.set_ylabel("m*/v")
right.legend()
plt.show()

# %%
rows = [e for e in ledger() if e.id.startswith("P1") or e.id.startswith("L-")]
for e in rows:
    print(f"{e.id:13s} {e.status:10s} {e.evidence[:110]}")
