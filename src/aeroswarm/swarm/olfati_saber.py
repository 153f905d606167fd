"""Olfati-Saber's flocking algorithms 1, 2 and 3 (IEEE TAC 51(3), 2006).

Agents are double integrators, q̇ = p, ṗ = u; the rule returns u [m/s²]. With the
σ-norm ‖z‖_σ = (√(1 + ε‖z‖²) − 1)/ε, its gradient σ_ε(z) = z/√(1 + ε‖z‖²), the bump
ρ_h, σ₁(z) = z/√(1 + z²), φ(z) = ½[(a + b) σ₁(z + c) + (a − b)] with c = |a − b|/√(4ab),
r_α = ‖r‖_σ, d_α = ‖d‖_σ, φ_α(z) = ρ_h(z/r_α) φ(z − d_α), a_ij = ρ_h(‖q_j − q_i‖_σ/r_α)
and n_ij = σ_ε(q_j − q_i):

* Algorithm 1 (α-agents only): u_i = c₁^α Σ_j φ_α(‖q_j − q_i‖_σ) n_ij + c₂^α Σ_j a_ij (p_j − p_i).
  The paper states it with unit gains (c₁^α = c₂^α = 1) and shows that it fragments
  from most initial states.
* Algorithm 2 adds the γ-agent (the group objective q_r, p_r):
  f_i^γ = −c₁^γ σ₁(q_i − q_r) − c₂^γ (p_i − p_r), with the vector σ₁(z) = z/√(1 + ‖z‖²).
  Here a migration velocity alone gives f_i^γ = −c₂^γ (p_i − p_r), a goal alone p_r = 0.
* Algorithm 3 adds a β-agent on every obstacle nearer than r′ (see
  :mod:`~aeroswarm.swarm.obstacles` for q̂_ik, p̂_ik):
  c₁^β φ_β(‖q̂_ik − q_i‖_σ) n̂_ik + c₂^β b_ik (p̂_ik − p_i), φ_β(z) = ρ_h(z/d_β)(σ₁(z − d_β) − 1),
  b_ik = ρ_h(‖q̂_ik − q_i‖_σ/d_β), d_β = ‖d′‖_σ, n̂_ik = σ_ε(q̂_ik − q_i). An agent inside
  an obstacle sees its β-agent mirrored to the outside, so it is pushed out.

The paper's values are the defaults: d = 7 m, r = 1.2 d, d′ = 0.6 d, r′ = 1.2 d′,
ε = 0.1, a = b = 5, h = 0.2 for φ_α and 0.9 for φ_β. The paper orders the gains
c₁^α < c₁^γ < c₁^β and takes c₂ = 2√c₁ for each; its values are not given, ours
(1, 2, 10) were chosen so that 100 agents from random positions form one α-lattice
within 60 s and 40 agents pass between two spheres without touching them
(tests/swarm). Two properties of the algorithm itself show there: the pairwise force
vanishes at contact (n_ij → 0), so in a squeezed lattice two agents can merge into a
stable coincident pair; and the γ-agent's pull compresses the lattice a little
(neighbour distances about 6 % below d).
"""

from __future__ import annotations

import math
from typing import ClassVar, Literal

from pydantic import model_validator

from aeroswarm.config.base import quantity
from aeroswarm.core.kernel import DroneLoop, kernel
from aeroswarm.swarm.fused import fused_rule_loop
from aeroswarm.swarm.obstacles import surface_point
from aeroswarm.swarm.rule import KernelRule, Output, SwarmContext, spacing_alias
from aeroswarm.swarm.rule_kernel import relative, rule_loop


@kernel(inline="always")
def sigma_norm(distance: float, epsilon: float) -> float:
    """‖z‖_σ = (√(1 + ε‖z‖²) − 1)/ε of a vector of norm ``distance``.

    Computed as ‖z‖²/(√(1 + ε‖z‖²) + 1), the same without cancellation near 0.
    """
    squared = distance * distance
    return squared / (math.sqrt(1.0 + epsilon * squared) + 1.0)


@kernel(inline="always")
def sigma_gradient_scale(distance: float, epsilon: float) -> float:
    """σ_ε(z) = z · this: 1/√(1 + ε‖z‖²), for a vector z of norm ``distance``."""
    return 1.0 / math.sqrt(1.0 + epsilon * distance * distance)


@kernel(inline="always")
def bump(z: float, h: float) -> float:
    """ρ_h(z): 1 below h, ½(1 + cos(π (z − h)/(1 − h))) on [h, 1], 0 beyond.

    On [h, 1], with t = (z − h)/(1 − h), ½(1 + cos(π t)) = sin²(π (1 − t)/2), an angle
    in [0, π/2] where :func:`sin_quarter_wave` is exact to rounding (and ρ_h(1) = 0
    exactly): the flocking loop runs 2–3 times faster than with libm's cos, which took
    two thirds of its time.
    """
    if z < h:
        return 1.0
    if z <= 1.0:
        s = sin_quarter_wave(0.5 * math.pi * (1.0 - z) / (1.0 - h))
        return s * s
    return 0.0


@kernel(inline="always")
def sin_quarter_wave(x: float) -> float:
    """sin x for |x| ≤ π/2: its Taylor series to x¹⁹ (remainder < (π/2)²¹/21! < 3e-16)."""
    x2 = x * x
    series = -1.0 / 121645100408832000.0  # −1/19!
    for coefficient in _SIN_TAYLOR:
        series = series * x2 + coefficient
    return x * series


_SIN_TAYLOR = tuple((-1.0) ** k / math.factorial(2 * k + 1) for k in range(8, -1, -1))
"""(−1)^k/(2k + 1)! for k = 8 … 0, Horner's order after the x¹⁹ term."""


@kernel(inline="always")
def sigma_1(z: float) -> float:
    """σ₁(z) = z/√(1 + z²)."""
    return z / math.sqrt(1.0 + z * z)


@kernel(inline="always")
def phi(z: float, a: float, b: float) -> float:
    """φ(z) = ½[(a + b) σ₁(z + c) + (a − b)], c = |a − b|/√(4ab): uneven sigmoid, φ(0) = 0."""
    c = abs(a - b) / math.sqrt(4.0 * a * b)
    return 0.5 * ((a + b) * sigma_1(z + c) + (a - b))


@kernel(inline="always")
def phi_alpha(z: float, r_alpha: float, d_alpha: float, h: float, a: float, b: float) -> float:
    """φ_α(z) = ρ_h(z/r_α) φ(z − d_α): the pairwise action, z = ‖q_j − q_i‖_σ."""
    return bump(z / r_alpha, h) * phi(z - d_alpha, a, b)


@kernel(inline="always")
def phi_beta(z: float, d_beta: float, h: float) -> float:
    """φ_β(z) = ρ_h(z/d_β)(σ₁(z − d_β) − 1): repulsion from a β-agent, z = ‖q̂ − q‖_σ."""
    return bump(z / d_beta, h) * (sigma_1(z - d_beta) - 1.0)


class OlfatiSaber(KernelRule):
    """Olfati-Saber (2006) flocking; parameters and defaults of the paper (module docstring)."""

    output: ClassVar[Output] = "acceleration"

    algorithm: Literal[1, 2, 3] = quantity(
        3, "", "1: α-agents only; 2: + γ-agent (objective); 3: + β-agents (obstacles)"
    )
    distance: float = quantity(7.0, "m", "desired inter-agent distance d", gt=0)
    range_ratio: float = quantity(1.2, "", "interaction range r = κ d", gt=1)
    obstacle_distance_ratio: float = quantity(0.6, "", "obstacle distance d′ = λ d", gt=0)
    obstacle_range_ratio: float = quantity(1.2, "", "obstacle range r′ = κ′ d′", gt=1)
    epsilon: float = quantity(0.1, "", "σ-norm parameter ε", gt=0, lt=1)
    phi_a: float = quantity(5.0, "", "φ parameter a (0 < a ≤ b)", gt=0)
    phi_b: float = quantity(5.0, "", "φ parameter b", gt=0)
    bump_alpha: float = quantity(0.2, "", "bump parameter h of φ_α and a_ij", gt=0, lt=1)
    bump_beta: float = quantity(0.9, "", "bump parameter h of φ_β and b_ik", gt=0, lt=1)
    c1_alpha: float = quantity(1.0, "1/s^2", "gradient gain c₁^α (agents)", ge=0)
    c1_gamma: float = quantity(2.0, "m/s^2", "gradient gain c₁^γ (objective)", ge=0)
    c1_beta: float = quantity(10.0, "1/s^2", "gradient gain c₁^β (obstacles)", ge=0)
    c2_alpha: float | None = quantity(None, "1/s", "velocity gain c₂^α (None: 2√c₁^α)", ge=0)
    c2_gamma: float | None = quantity(None, "1/s", "velocity gain c₂^γ (None: 2√c₁^γ)", ge=0)
    c2_beta: float | None = quantity(None, "1/s", "velocity gain c₂^β (None: 2√c₁^β)", ge=0)
    max_neighbors: int | None = quantity(
        None, "", "only the k nearest neighbours (None: all)", ge=1
    )

    @model_validator(mode="after")
    def _a_at_most_b(self) -> OlfatiSaber:
        if self.phi_a > self.phi_b:
            raise ValueError(f"phi_b: must be ≥ phi_a = {self.phi_a:g} (got {self.phi_b:g})")
        return self

    spacing = spacing_alias(
        "distance", "The inter-agent distance d [m]; setting it rescales r, d′ and r′ with it."
    )

    @property
    def neighbor_radius(self) -> float:
        """r = κ d [m]."""
        return self.range_ratio * self.distance

    def gains(self) -> tuple[float, float, float, float, float, float]:
        """(c₁^α, c₂^α, c₁^γ, c₂^γ, c₁^β, c₂^β), with c₂ = 2√c₁ where not given."""
        pairs = [
            (self.c1_alpha, self.c2_alpha),
            (self.c1_gamma, self.c2_gamma),
            (self.c1_beta, self.c2_beta),
        ]
        return tuple(v for c1, c2 in pairs for v in (c1, 2.0 * math.sqrt(c1) if c2 is None else c2))

    def kernel_loop(self, agents: int, context: SwarmContext) -> tuple[DroneLoop, tuple]:
        """The loop and its parameters (:meth:`loop_parameters`)."""
        return _command_loop, self.loop_parameters()

    @property
    def pairwise(self) -> bool:
        """A sum of pair terms when every neighbour within r counts (no ``max_neighbors``)."""
        return self.max_neighbors is None

    def fused_kernel_loop(self, agents: int, context: SwarmContext) -> tuple[DroneLoop, tuple]:
        """The loop on candidate lists and its parameters (:meth:`loop_parameters`)."""
        return _fused_loop, self.loop_parameters()

    def loop_parameters(self) -> tuple:
        """(γ on, β on, ε, 1/ε, 1/r_α, d_α, h_α, a, b, d_β, r′, h_β, the gains) of the loops."""
        eps = self.epsilon
        d_obstacle = self.obstacle_distance_ratio * self.distance
        # Reciprocals, multiplied in the loop: 12 % faster than dividing there.
        return (
            self.algorithm >= 2,
            self.algorithm == 3,
            eps,
            1.0 / eps,
            1.0 / sigma_norm(self.neighbor_radius, eps),
            sigma_norm(self.distance, eps),
            self.bump_alpha,
            self.phi_a,
            self.phi_b,
            sigma_norm(d_obstacle, eps),
            self.obstacle_range_ratio * d_obstacle,
            self.bump_beta,
            *self.gains(),
        )


@kernel(inline="always")
def _agent_command(i, q0, q1, q2, v0, v1, v2, neighbors, obstacles, objective, dims, parameters):
    """u_i [m/s²] of Algorithm 1, 2 or 3 (module docstring; arguments: ``rule_loop``)."""
    offsets, indices, seen_positions, seen_velocities = neighbors
    u0 = u1 = u2 = 0.0
    for m in range(offsets[i], offsets[i + 1]):  # α-agents
        j = indices[m]
        z0, z1, z2 = relative(seen_positions, j, q0, q1, q2, dims)
        a0, a1, a2 = _alpha_term(
            z0,
            z1,
            z2,
            z0 * z0 + z1 * z1 + z2 * z2,
            seen_velocities[j, 0] - v0,
            seen_velocities[j, 1] - v1,
            seen_velocities[j, 2] - v2,
            parameters,
        )
        u0 += a0
        u1 += a1
        u2 += a2
    return _own_terms(u0, u1, u2, q0, q1, q2, v0, v1, v2, obstacles, objective, dims, parameters)


@kernel(inline="always")
def _alpha_term(z0, z1, z2, squared, w0, w1, w2, parameters):
    """One α-agent's term c₁^α φ_α(‖z‖_σ) n_ij + c₂^α a_ij w, for q_j − q_i = z [m]
    (‖z‖² = ``squared``) and p_j − p_i = w [m/s]: zero from r on. Without branches
    (ρ_h's cases are selected), so that the candidate loop pipelines."""
    eps, inv_eps, inv_r_alpha, d_alpha, h_alpha, a, b = parameters[2:9]
    c1_alpha, c2_alpha = parameters[12:14]
    root = math.sqrt(1.0 + eps * squared)
    z_sigma = (root - 1.0) * inv_eps  # ‖q_j − q_i‖_σ
    x = z_sigma * inv_r_alpha
    # ρ_h(x) (see bump): 1 below h, the quarter wave on [h, 1), 0 from 1 on.
    s = sin_quarter_wave(0.5 * math.pi * (1.0 - min(max(x, h_alpha), 1.0)) / (1.0 - h_alpha))
    adjacency = 1.0 if x < h_alpha else (s * s if x < 1.0 else 0.0)
    gradient = c1_alpha * adjacency * phi(z_sigma - d_alpha, a, b) / root
    consensus = c2_alpha * adjacency
    return (
        gradient * z0 + consensus * w0,
        gradient * z1 + consensus * w1,
        gradient * z2 + consensus * w2,
    )


@kernel(inline="always")
def _own_terms(u0, u1, u2, q0, q1, q2, v0, v1, v2, obstacles, objective, dims, parameters):
    """u [m/s²], the α-agents' sum, plus the γ-agent's and the β-agents' terms."""
    kinds, geometry = obstacles
    migration, goal = objective[:2]
    use_gamma, use_beta, eps = parameters[:3]
    d_beta, r_beta, h_beta = parameters[9:12]
    c1_gamma, c2_gamma, c1_beta, c2_beta = parameters[14:]
    if use_gamma:  # γ-agent
        if not math.isnan(goal[0]):
            e0, e1, e2 = q0 - goal[0], q1 - goal[1], q2 - goal[2]
            pull = c1_gamma / math.sqrt(1.0 + e0 * e0 + e1 * e1 + e2 * e2)
            u0 -= pull * e0
            u1 -= pull * e1
            u2 -= pull * e2
        if not (math.isnan(goal[0]) and math.isnan(migration[0])):
            p0 = p1 = p2 = 0.0
            if not math.isnan(migration[0]):
                p0, p1, p2 = migration[0], migration[1], migration[2]
            u0 -= c2_gamma * (v0 - p0)
            u1 -= c2_gamma * (v1 - p1)
            u2 -= c2_gamma * (v2 - p2)
    for k in range(kinds.shape[0] if use_beta else 0):  # β-agents
        _, _, _, w0, w1, w2, n0, n1, n2, s = surface_point(
            kinds[k], geometry[k], q0, q1, q2, v0, v1, v2
        )
        if abs(s) >= r_beta:
            continue
        z0, z1, z2 = -abs(s) * n0, -abs(s) * n1, -abs(s) * n2  # q̂ − q, mirrored inside
        if dims == 2:
            z2 = 0.0
        squared = z0 * z0 + z1 * z1 + z2 * z2
        root = math.sqrt(1.0 + eps * squared)
        z_sigma = squared / (root + 1.0)
        weight = bump(z_sigma / d_beta, h_beta)
        if weight == 0.0:
            continue
        gradient = c1_beta * weight * (sigma_1(z_sigma - d_beta) - 1.0) / root  # φ_β n̂
        damping = c2_beta * weight
        u0 += gradient * z0 + damping * (w0 - v0)
        u1 += gradient * z1 + damping * (w1 - v1)
        u2 += gradient * z2 + damping * (w2 - v2)
    return u0, u1, u2


_command_loop = rule_loop(_agent_command)
_fused_loop = fused_rule_loop(_alpha_term, _own_terms)
