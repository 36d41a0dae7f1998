"""The genetic algorithm on via points (course §4.3, fitness (4.1); thesis Algorithm 3, App. A.2.2, fitness (4.1)).

:func:`ga` runs one step per function: the feasible initial population (:func:`_initial_population`,
4.2.1), the fitness (:func:`_evaluate`), the ranking (:meth:`_Population.ranked`), tournament selection
(:func:`_select`), single-point crossover (:func:`_crossover`, Fig. 4.3), mutation (:func:`_mutate`),
the straightening operator (:func:`_straighten`) and elitism (:func:`_elitism`, 4.2.4.1). It stops
after a fixed number of generations.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass, replace

import numpy as np
from scipy.sparse import csr_matrix

from .._checks import array, count, fraction, shown, work
from .._checks import seed as check_seed
from .geometry import GRAZING_TOL, ArrayLike, Obstacle, path_length
from .result import PlanResult, Query, _failure, _trivial, _verified
from .roadmap import _learn_and_query, _shortcut

#: the largest settings of :func:`ga`: generations, population, via points, and the segments checked in all
MAX_GENERATIONS = 100_000
MAX_POPULATION = 10_000
MAX_VIA = 1000
MAX_SEGMENTS = 50_000_000


@dataclass(frozen=True)
class _Settings:
    """The checked parameters of :func:`ga` (see there)."""

    generations: int
    population: int
    n_elite: int
    mutation: float
    crossover: float
    n_via: int
    sigma: tuple[float, float]
    tournament: int
    straighten: bool

    @classmethod
    def checked(
        cls, generations, population, elitism, mutation, crossover, n_via, mutation_scale, tournament, straighten
    ) -> _Settings:
        generations = count(generations, "generations", 0, MAX_GENERATIONS, "the elite changes little by then")
        population = count(population, "population", 2, MAX_POPULATION, "a larger population only repeats itself")
        n_via = count(n_via, "n_via", 1, MAX_VIA, "a path with that many via points is a dense polyline")
        tournament = count(tournament, "tournament", 1, population)
        work(
            generations * float(population) * (n_via + 1),
            "the number of segments to check, generations x population x (n_via + 1),",
            MAX_SEGMENTS,
            "take fewer generations or a smaller population",
        )
        elitism, mutation, crossover = (fraction(v, k) for k, v in (("elitism", elitism), ("mutation", mutation),
                                                                     ("crossover", crossover)))  # fmt: skip
        n_elite = int(round(elitism * population))
        if n_elite >= population:
            raise ValueError(f"elitism {elitism} leaves no room for offspring in a population of {population}")
        sig = array(mutation_scale, "mutation_scale", (2,))
        if not np.all(sig > 0):
            raise ValueError(f"mutation_scale must be two positive numbers, got {shown(mutation_scale)}")
        sig0, sig1 = (float(x) for x in sig)
        return cls(
            generations, population, n_elite, mutation, crossover, n_via, (sig0, sig1), tournament, bool(straighten)
        )

    def sigma_at(self, gen: int) -> float:
        """Mutation step in generation ``gen``: geometric from ``sigma[0]`` to ``sigma[1]``."""
        sig0, sig1 = self.sigma
        return sig0 * (sig1 / sig0) ** (gen / max(1, self.generations - 1))


# ----------------------------------------------------------------------------
# fitness and the straightening operator
# ----------------------------------------------------------------------------
def _full_paths(via: np.ndarray, s: np.ndarray, g: np.ndarray) -> np.ndarray:
    """(n_pop, n_via, 2) via points -> (n_pop, n_via + 2, 2) paths start, via..., goal."""
    n_ind = len(via)
    return np.concatenate([np.broadcast_to(s, (n_ind, 1, 2)), via, np.broadcast_to(g, (n_ind, 1, 2))], axis=1)


def _evaluate(via: np.ndarray, q: Query) -> tuple[np.ndarray, np.ndarray]:
    """Fitness (4.1) and violation (number of colliding segments) of every chromosome."""
    full = _full_paths(via, q.start, q.goal)
    n_ind, m, _ = full.shape
    free = q.free(full[:, :-1].reshape(-1, 2), full[:, 1:].reshape(-1, 2))
    length = np.linalg.norm(np.diff(full, axis=1), axis=2).sum(axis=1)
    return length, (~free).reshape(n_ind, m - 1).sum(axis=1)


def _straighten(via: np.ndarray, q: Query) -> np.ndarray:
    """Straightening operator: a via point whose neighbours see each other moves to their midpoint.

    Applied to the odd-numbered via points, then to the even-numbered ones, in
    all chromosomes at once. The path gets shorter (triangle inequality) and
    cannot start colliding: the new segments are halves of a free segment.
    """
    full = _full_paths(via, q.start, q.goal).copy()
    m = full.shape[1]
    for first in (1, 2):  # odd via points, then even ones: neighbours fixed within a sweep
        idx = np.arange(first, m - 1, 2)
        if idx.size == 0:
            continue
        prev, nxt = full[:, idx - 1].reshape(-1, 2), full[:, idx + 1].reshape(-1, 2)
        ok = q.free(prev, nxt).reshape(len(full), idx.size)
        mid = 0.5 * (full[:, idx - 1] + full[:, idx + 1])
        full[:, idx] = np.where(ok[..., None], mid, full[:, idx])
    return full[:, 1:-1]


# ----------------------------------------------------------------------------
# initial population (4.2.1)
# ----------------------------------------------------------------------------
def _resample_via(path: np.ndarray, n: int) -> np.ndarray:
    """Interior nodes of ``path`` padded to ``n`` by splitting its longest segments (same geometry)."""
    p = [q for q in path]
    while len(p) - 2 < n:
        seg = np.linalg.norm(np.diff(np.array(p), axis=0), axis=1)
        i = int(np.argmax(seg))
        p.insert(i + 1, 0.5 * (p[i] + p[i + 1]))
    return np.array(p[1:-1])


def _random_paths(rng: np.random.Generator, size: int, n_via: int, q: Query, max_batches: int) -> tuple[list, int]:
    """Up to ``size`` feasible random paths: via points uniform in the bounds, ordered along start -> goal.

    Candidates are drawn in batches of 256 and kept only if every segment is free.
    Returns the via points found and the number of candidates checked.
    """
    axis = q.goal - q.start
    found, checked = [], 0
    for _ in range(max_batches):
        cand = rng.uniform(q.bounds[:, 0], q.bounds[:, 1], size=(256, n_via, 2))
        order = np.argsort((cand - q.start) @ axis, axis=1)
        cand = np.take_along_axis(cand, order[..., None], axis=1)
        _, viol = _evaluate(cand, q)
        checked += len(cand)
        found.extend(cand[viol == 0][: size - len(found)])
        if len(found) >= size:
            break
    return found, checked


def _roadmap_routes(rng: np.random.Generator, n: int, q: Query) -> tuple[list | None, str]:
    """``n`` feasible paths from a probabilistic roadmap (200 nodes, k = 10, up to 4 rounds).

    The first is the roadmap's shortest route, the others shortest routes with randomly perturbed
    edge weights (a failed query repeats the first); all are shortcut. Returns the paths, or None
    and the reason.
    """
    res, _ = _learn_and_query(rng, q, 200, 10, 4, smooth=False)
    if not res.converged:
        return None, f"no feasible initial path: {res.message}"
    rm = res.roadmap
    paths = [_shortcut(res.points, q.obstacles, q.clearance, q.bounds)]
    coo = rm.graph.tocoo()
    while len(paths) < n:
        w = coo.data * rng.uniform(1.0, 3.0, size=coo.data.shape)
        pert = replace(rm, graph=csr_matrix((w, (coo.row, coo.col)), shape=rm.graph.shape))
        r = pert.query(q.start, q.goal, smooth=False)
        paths.append(_shortcut(r.points, q.obstacles, q.clearance, q.bounds) if r.converged else paths[0])
    return paths, ""


def _initial_population(
    rng: np.random.Generator, size: int, n_via: int, q: Query, max_batches: int
) -> tuple[np.ndarray | None, int, str]:
    """Feasible random paths (4.2.1), see :func:`_random_paths`.

    If that does not give ``size`` paths (cluttered scenes), the rest are routes
    through a probabilistic roadmap (:func:`_roadmap_routes`), padded to a common
    number of via points.
    Returns (via points (size, n, 2) or None, number of candidates checked, message).
    """
    found, checked = _random_paths(rng, size, n_via, q, max_batches)
    if len(found) >= size:
        return np.array(found), checked, "random initial paths"
    routes, why = _roadmap_routes(rng, size - len(found), q)
    if routes is None:
        return None, checked, why
    n = max([n_via] + [len(p) - 2 for p in routes])
    fill = [_resample_via(p, n) for p in routes]
    how = f"{len(found)} random paths + {len(fill)} roadmap routes"
    found = [_resample_via(np.vstack([q.start, v, q.goal]), n) for v in found] + fill
    return np.array(found[:size]), checked, how


# ----------------------------------------------------------------------------
# the genetic operators
# ----------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class _Population:
    """Chromosomes ``via`` (n, n_via, 2) with their ``fitness`` (4.1) and ``violation`` (colliding segments)."""

    via: np.ndarray
    fitness: np.ndarray
    violation: np.ndarray

    @classmethod
    def evaluated(cls, via: np.ndarray, q: Query) -> _Population:
        return cls(via, *_evaluate(via, q))

    def ranked(self) -> _Population:
        """Sorted best first: feasible before infeasible, then fewer colliding segments, then shorter."""
        order = np.lexsort((self.fitness, self.violation, self.violation > 0))
        return _Population(self.via[order], self.fitness[order], self.violation[order])


def _select(rng: np.random.Generator, pop: np.ndarray, n: int, tournament: int) -> np.ndarray:
    """Tournament selection of ``n`` parents on rank positions (``pop`` is sorted best first); copies."""
    return pop[rng.integers(len(pop), size=(n, tournament)).min(axis=1)].copy()


def _crossover(rng: np.random.Generator, kids: np.ndarray, n: int, rate: float) -> None:
    """Single-point crossover (Fig. 4.3), in place: pairs (0, 1), (2, 3), ... of the first ``n`` rows.

    With probability ``rate`` a pair exchanges the via points after one random cut.
    """
    n_genes = kids.shape[1]
    for i in range(0, n, 2):
        if n_genes > 1 and rng.random() < rate:
            cut = int(rng.integers(1, n_genes))
            tail = kids[i, cut:].copy()
            kids[i, cut:] = kids[i + 1, cut:]
            kids[i + 1, cut:] = tail


def _mutate(rng: np.random.Generator, kids: np.ndarray, rate: float, sigma: float, bounds: np.ndarray) -> np.ndarray:
    """Gene by gene: with probability ``rate`` a Gaussian step ``sigma * (bounds span)``; clipped to the bounds."""
    hit = rng.random(kids.shape[:2]) < rate
    kids[hit] += rng.normal(0.0, sigma, size=(int(hit.sum()), 2)) * (bounds[:, 1] - bounds[:, 0])
    return np.clip(kids, bounds[:, 0], bounds[:, 1])


def _offspring(rng: np.random.Generator, pop: np.ndarray, q: Query, st: _Settings, gen: int) -> np.ndarray:
    """The children of generation ``gen``: selection, crossover, mutation, straightening."""
    n_child = st.population - st.n_elite
    kids = _select(rng, pop, n_child + 1, st.tournament)  # one spare parent for an odd number of children
    _crossover(rng, kids, n_child, st.crossover)
    kids = _mutate(rng, kids[:n_child], st.mutation, st.sigma_at(gen), q.bounds)
    return _straighten(kids, q) if st.straighten else kids


def _elitism(pop: _Population, kids: _Population, n_elite: int) -> _Population:
    """The next generation (4.2.4.1): the ``n_elite`` best of ``pop`` pass unchanged, the children fill up; ranked."""
    via = np.concatenate([pop.via[:n_elite], kids.via])
    fitness = np.concatenate([pop.fitness[:n_elite], kids.fitness])
    return _Population(via, fitness, np.concatenate([pop.violation[:n_elite], kids.violation])).ranked()


def _drop_redundant(p: np.ndarray, q: Query, tol: float = GRAZING_TOL) -> np.ndarray:
    """Remove nodes that lie on the segment joining their neighbours (the geometry is unchanged).

    "On the segment" means a detour below ``tol``; the shortcut is collision-checked anyway.
    """
    out = [p[0]]
    for i in range(1, len(p) - 1):
        a, x, nxt = out[-1], p[i], p[i + 1]
        detour = np.linalg.norm(x - a) + np.linalg.norm(nxt - x) - np.linalg.norm(nxt - a)
        if detour > tol or not q.free(a[None], nxt[None])[0]:
            out.append(x)
    out.append(p[-1])
    return np.array(out)


# ----------------------------------------------------------------------------
# the planner
# ----------------------------------------------------------------------------
def ga(start: ArrayLike, goal: ArrayLike, obstacles: Iterable[Obstacle], bounds, generations: int = 200,
       population: int = 15, elitism: float = 0.2, mutation: float = 0.015, crossover: float = 0.75,
       n_via: int = 4, seed: int | None = 0, clearance: float = 0.0,
       mutation_scale: tuple[float, float] = (0.1, 0.005), tournament: int = 2, straighten: bool = True,
       init_batches: int = 40) -> PlanResult:  # fmt: skip
    """Plan with a genetic algorithm (course §4.3; thesis Algorithm 3, App. A.2.2; parameters of Tables 4.1 / 4.4).

    * **Chromosome** = a path start -> ``n_via`` via points -> goal; each
      **gene** is one via point (x, y), real-valued ("decimal") coding.
    * **Initial population** (4.2.1): feasible random paths, see
      ``_initial_population`` (random via points ordered along start -> goal,
      kept only if collision-free; roadmap routes as a fallback).
    * **Fitness** = path length (4.1); smaller is better.
    * **Infeasible offspring** are kept but ranked behind every feasible path
      (feasibility first, then among infeasible paths fewer colliding
      segments, then length). As the initial population is feasible and the
      elite is the top of that ranking, the elite is always feasible.
    * **Selection**: binary tournament (``tournament`` = 2) on that ranking.
    * **Crossover**: with probability ``crossover`` a selected pair exchanges
      the via points after one random cut (single-point crossover, Fig. 4.3),
      otherwise the pair is copied.
    * **Elitism**: the best ``round(elitism * population)`` chromosomes pass
      unchanged into the next generation (4.2.4.1).
    * **Mutation**: every gene of every offspring is perturbed with
      probability ``mutation`` by a Gaussian step with standard deviation
      ``sigma * (bounds span)``, ``sigma`` shrinking geometrically over the
      run from ``mutation_scale[0]`` to ``mutation_scale[1]`` (coarse search
      first, fine-tuning later); the result is clipped to the bounds.
    * **Straightening** (an extra operator, not in the thesis; ``straighten=False``
      switches it off): a via point whose two neighbours see each other moves
      to their midpoint. It removes detours that mutation alone, at 1.5 % per
      gene, would take very long to iron out.
    * **Stopping rule**: a fixed number of ``generations``.

    The result is the best feasible chromosome, with no local refinement; a
    cosmetic post-step only drops via points that lie on the segment between
    their neighbours, which leaves the path and its length unchanged
    (``raw_length`` is the fitness of the chromosome itself). ``history[i]``
    is the best feasible fitness in generation i (``history[0]``: the initial
    population). No feasible initial path -> ``converged=False``.

    Parameters
    ----------
    start, goal : (2,) array_like
        End points (m); ``ValueError`` if outside ``bounds`` or inside an obstacle.
    obstacles, bounds, clearance
        The scene, as in :func:`shortest_path`.
    generations : int
        Number of generations ``n_gen`` (the thesis' "iterations").
    population : int
        Size ``n_pop`` of the population.
    elitism : float
        Rate of elitism: fraction of the population copied unchanged.
    mutation : float
        Rate of mutation: probability that one gene (via point) is mutated.
    crossover : float
        Crossover fraction: probability that a selected pair is recombined.
    n_via : int
        Via points per chromosome (more only if the roadmap fallback needs them).
    seed : int or None
        Seed of ``numpy.random.default_rng``.
    mutation_scale : (float, float)
        First and last mutation step, as fractions of the bounds' span.
    tournament : int
        Tournament size of the selection.
    straighten : bool
        Apply the straightening operator to every new chromosome.
    init_batches : int
        Batches of 256 random candidate paths tried before the roadmap fallback.

    Returns
    -------
    PlanResult
        ``method="ga"`` with ``history`` and ``n_evaluations`` (fitness evaluations).

    Examples
    --------
    >>> from deltacourse.planning import Rectangle, WORKSPACE_XY, is_collision_free
    >>> sq = Rectangle((0.0, 0.0), (0.02, 0.02))
    >>> res = ga((-0.08, -0.08), (0.08, 0.08), [sq], WORKSPACE_XY, seed=0)
    >>> res.success, is_collision_free(res.points, [sq]), res.length < 1.005 * 0.2280625
    (True, True, True)
    >>> bool(np.all(np.diff(res.history) <= 0))     # elitism: never worse
    True
    """
    q = Query.checked(start, goal, obstacles, bounds, clearance)
    st = _Settings.checked(
        generations, population, elitism, mutation, crossover, n_via, mutation_scale, tournament, straighten
    )
    rng = np.random.default_rng(check_seed(seed))
    init_batches = count(init_batches, "init_batches", 0, 1000, "the roadmap fallback takes over")
    if q.coincide:
        return _trivial("ga", q)
    via, checked, how = _initial_population(rng, st.population, st.n_via, q, init_batches)
    if via is None:
        return _failure("ga", how, q.clearance, n_evaluations=checked)
    pop = _Population.evaluated(_straighten(via, q) if st.straighten else via, q).ranked()
    n_eval = st.population
    best, best_fit = pop.via[0].copy(), float(pop.fitness[0])
    history = [best_fit]
    for gen in range(st.generations):
        kids = _Population.evaluated(_offspring(rng, pop.via, q, st, gen), q)
        pop = _elitism(pop, kids, st.n_elite)
        n_eval += len(kids.via)
        feasible = pop.violation[0] == 0
        if feasible and pop.fitness[0] < best_fit:
            best, best_fit = pop.via[0].copy(), float(pop.fitness[0])
        history.append(float(pop.fitness[0]) if feasible else math.inf)

    pts = _drop_redundant(np.vstack([q.start, best, q.goal]), q)
    length = path_length(pts)
    msg = (
        f"best of {st.generations} generations x {st.population} ({how}): {length:.5f} m, "
        f"{len(pts) - 2} of {pop.via.shape[1]} via points not redundant"
    )
    result = PlanResult(
        pts,
        length,
        "ga",
        True,
        msg,
        raw_length=best_fit,
        n_evaluations=n_eval,
        history=np.array(history),
        clearance=q.clearance,
    )
    return _verified(result, q)
