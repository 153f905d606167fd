"""The neighbour graph taken as undirected: its components, a breadth-first patch, and
its algebraic connectivity λ₂ (the second-smallest eigenvalue of the Laplacian
L = D − A, Fiedler 1973).

λ₂ is found by shift-invert Lanczos (ARPACK's implicitly restarted Lanczos, Lehoucq,
Sorensen & Yang 1998) on the Laplacian *deflated* of its known null vector 1: the
operator x ↦ P (L + δI)⁻¹ P x, P = I − 11ᵀ/m, has the eigenvalue 0 on 1 and
1/(λ_k + δ) on the other eigenvectors, so its largest one is 1/(λ₂ + δ), well apart
from the next, 1/(λ₃ + δ), for a small δ > 0 (L + δI is positive definite and is
factored once, as a symmetric matrix without pivoting). A connected graph of 2,000
agents takes a few milliseconds this way, about 10-20 times less than shifting about
−1 without deflation, where all the small eigenvalues crowd about 1 and Lanczos needs
many restarts (docs/flocking.md has the table).
"""

from __future__ import annotations

import math

import numpy as np
import scipy.linalg
import scipy.sparse
import scipy.sparse.linalg

from aeroswarm.core.kernel import kernel
from aeroswarm.swarm.neighbors import Neighbors

DENSE_EIGEN_MAX_AGENTS = 64
"""Up to this many agents λ₂ comes from a dense symmetric eigen-solver."""

SHIFT_PER_DEGREE = 1e-9
"""The shift δ of the factored L + δI, relative to the largest degree."""

EIGEN_TOLERANCE = 1e-12
"""Relative accuracy of the Lanczos eigenvalue."""

LANCZOS_VECTORS = 8
"""Lanczos basis size between restarts (ARPACK's ncv)."""


def component_labels(neighbors: Neighbors) -> tuple[int, np.ndarray]:
    """Connected components of the undirected neighbour graph: their number, and a
    label in [0, N_cc) per agent (union-find with path halving, Tarjan & van Leeuwen 1984)."""
    return _components(neighbors.offsets, neighbors.indices)


@kernel(inline="always")
def _root(parent, i):
    while parent[i] != i:
        parent[i] = parent[parent[i]]
        i = parent[i]
    return i


@kernel
def _components(offsets, indices):
    n = offsets.shape[0] - 1
    parent = np.arange(n)
    for i in range(n):
        for m in range(offsets[i], offsets[i + 1]):
            a, b = _root(parent, i), _root(parent, indices[m])
            if a != b:
                parent[max(a, b)] = min(a, b)
    labels = np.empty(n, dtype=np.int64)
    count = 0
    for i in range(n):
        root = _root(parent, i)
        if root == i:
            labels[i] = count
            count += 1
        else:
            labels[i] = labels[root]  # a root has a smaller index, so it is labelled
    return count, labels


def connectivity(
    neighbors: Neighbors,
    max_agents: int = 2000,
    rng: np.random.Generator | None = None,
    components: int | None = None,
) -> float:
    """λ₂/N of the undirected neighbour graph (NaN for fewer than two agents).

    A disconnected graph gives 0 exactly (``components``: its number of components if
    already counted). Beyond ``max_agents`` agents λ₂ is estimated on a patch: the
    first ``max_agents`` agents reached by a breadth-first search from one agent (drawn
    from ``rng``, agent 0 without one; neighbours visited in index order), a connected
    subgraph, and the value is λ₂ of that patch over its size. It then measures how
    well knit the flock is locally; the whole graph's λ₂/N is too small to matter there.
    """
    n = neighbors.n
    if n < 2:
        return math.nan
    if components is None:
        components = component_labels(neighbors)[0]
    if components > 1:
        return 0.0
    offsets, indices = _undirected(neighbors.offsets, neighbors.indices)
    if n > max_agents:
        start = int(rng.integers(n)) if rng is not None else 0
        patch = np.sort(_breadth_first(offsets, indices, start, max_agents))
        offsets, indices = _subgraph(offsets, indices, patch)
    return _fiedler_value(offsets, indices) / (offsets.shape[0] - 1)


def algebraic_connectivity(adjacency: scipy.sparse.spmatrix) -> float:
    """λ₂ of L = D − A for a symmetric 0/1 adjacency matrix (module docstring)."""
    adjacency = scipy.sparse.csr_matrix(adjacency)
    adjacency.setdiag(0)
    adjacency.eliminate_zeros()
    adjacency.sort_indices()
    offsets = adjacency.indptr.astype(np.int64)
    return _fiedler_value(offsets, adjacency.indices.astype(np.int32))


def _fiedler_value(offsets: np.ndarray, indices: np.ndarray) -> float:
    """λ₂ of the Laplacian of a symmetric graph in CSR form without self-links."""
    m = offsets.shape[0] - 1
    degrees = np.diff(offsets).astype(np.float64)
    if m <= DENSE_EIGEN_MAX_AGENTS:
        laplacian = np.diag(degrees)
        laplacian[np.repeat(np.arange(m), np.diff(offsets)), indices] = -1.0
        return float(scipy.linalg.eigvalsh(laplacian, subset_by_index=[1, 1])[0])
    shift = SHIFT_PER_DEGREE * max(float(degrees.max()), 1.0)
    data, rows, starts = _shifted_laplacian(offsets, indices, shift)
    # Symmetric, so its CSR arrays are its CSC arrays.
    factor = scipy.sparse.linalg.splu(
        scipy.sparse.csc_matrix((data, rows, starts), shape=(m, m)),
        permc_spec="MMD_AT_PLUS_A",
        diag_pivot_thresh=0.0,
        options={"SymmetricMode": True},
    )

    def deflated_inverse(x: np.ndarray) -> np.ndarray:
        y = factor.solve(x.ravel() - x.mean())
        return y - y.mean()

    operator = scipy.sparse.linalg.LinearOperator((m, m), deflated_inverse, dtype=np.float64)
    start = np.cos(np.arange(m) * 0.7 + 0.3)  # fixed: the same graph gives the same value
    value = scipy.sparse.linalg.eigsh(
        operator,
        k=1,
        which="LA",
        v0=start - start.mean(),
        ncv=min(LANCZOS_VECTORS, m - 1),
        tol=EIGEN_TOLERANCE,
        return_eigenvectors=False,
    )[0]
    return float(1.0 / value - shift)


@kernel
def _undirected(offsets, indices):
    """The symmetric CSR (offsets int64, indices int32) of the links taken both ways,
    each once, every row sorted."""
    n = offsets.shape[0] - 1
    starts = np.zeros(n + 1, dtype=np.int64)
    for i in range(n):
        for m in range(offsets[i], offsets[i + 1]):
            starts[i + 1] += 1
            starts[indices[m] + 1] += 1
    for i in range(n):
        starts[i + 1] += starts[i]
    both = np.empty(starts[n], dtype=np.int32)
    cursor = starts[:-1].copy()
    for i in range(n):
        for m in range(offsets[i], offsets[i + 1]):
            j = indices[m]
            both[cursor[i]] = j
            cursor[i] += 1
            both[cursor[j]] = i
            cursor[j] += 1
    out_offsets = np.zeros(n + 1, dtype=np.int64)
    used = 0  # rows are compacted in place: the write never passes the read
    for i in range(n):
        first = starts[i]
        for k in range(first + 1, starts[i + 1]):  # insertion sort: rows are short
            value = both[k]
            slot = k
            while slot > first and both[slot - 1] > value:
                both[slot] = both[slot - 1]
                slot -= 1
            both[slot] = value
        row_start = used
        for k in range(first, starts[i + 1]):
            if (used == row_start or both[k] != both[used - 1]) and both[k] != i:
                both[used] = both[k]
                used += 1
        out_offsets[i + 1] = used
    return out_offsets, both[:used]


@kernel
def _breadth_first(offsets, indices, start, limit):
    """The first ``limit`` agents a breadth-first search from ``start`` reaches."""
    n = offsets.shape[0] - 1
    seen = np.zeros(n, dtype=np.bool_)
    queue = np.empty(min(limit, n), dtype=np.int64)
    queue[0] = start
    seen[start] = True
    head, tail = 0, 1
    while head < tail and tail < limit:
        i = queue[head]
        head += 1
        for m in range(offsets[i], offsets[i + 1]):
            j = indices[m]
            if not seen[j] and tail < limit:
                seen[j] = True
                queue[tail] = j
                tail += 1
    return queue[:tail]


@kernel
def _subgraph(offsets, indices, nodes):
    """The CSR of the graph induced by ``nodes`` (sorted), renumbered 0 … len − 1."""
    n = offsets.shape[0] - 1
    label = np.full(n, -1, dtype=np.int64)
    for k in range(nodes.shape[0]):
        label[nodes[k]] = k
    size = 0
    for k in range(nodes.shape[0]):
        size += offsets[nodes[k] + 1] - offsets[nodes[k]]
    out_offsets = np.zeros(nodes.shape[0] + 1, dtype=np.int64)
    out = np.empty(size, dtype=np.int32)
    used = 0
    for k in range(nodes.shape[0]):
        i = nodes[k]
        for m in range(offsets[i], offsets[i + 1]):
            if label[indices[m]] >= 0:
                out[used] = label[indices[m]]
                used += 1
        out_offsets[k + 1] = used
    return out_offsets, out[:used]


@kernel
def _shifted_laplacian(offsets, indices, shift):
    """CSR (data, columns, row starts) of L + shift·I, the diagonal in its place in
    each sorted row."""
    n = offsets.shape[0] - 1
    starts = np.empty(n + 1, dtype=np.int64)
    data = np.empty(offsets[n] + n)
    columns = np.empty(offsets[n] + n, dtype=np.int32)
    used = 0
    for i in range(n):
        starts[i] = used
        diagonal = False
        for m in range(offsets[i], offsets[i + 1]):
            j = indices[m]
            if not diagonal and j > i:
                data[used], columns[used] = offsets[i + 1] - offsets[i] + shift, i
                used += 1
                diagonal = True
            data[used], columns[used] = -1.0, j
            used += 1
        if not diagonal:
            data[used], columns[used] = offsets[i + 1] - offsets[i] + shift, i
            used += 1
    starts[n] = used
    return data, columns, starts
