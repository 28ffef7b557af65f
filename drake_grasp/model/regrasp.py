"""The regrasp supervisor: when the estimator has converged and its own models say the grasp can
be improved, relocate one or two contacts and let the estimator run again (math core, float).

The composition of §3.1.4 is "a force closure heuristic directing a best only search which is
subsequently optimized locally": force closure picks the faces, moment closure refines the
contacts on them, and a run ends on whatever faces it picked. The method's successors
(Coelho and Grupen's control basis for multifingered grasps) sequence the same closed-loop
controllers over subsets of the contacts under a supervisor that decides when a converged
grasp is not good enough and which contacts to move. This module is that supervisor's
decision, written once for the batched loop (:func:`drake_grasp.estimator.loop.estimate`) and the
Diagram (:class:`~drake_grasp.systems.behaviour_systems.RegraspSupervisorSystem`).

It decides from what the behaviours already know -- the object model, the current contacts
and the moment-closure behaviour's facet model (Eq 25, 26) -- never from the exhaustive table
of :func:`~drake_grasp.model.evaluation.best_residual`, which only judges it:

1. At convergence each contact is on a face. A *candidate* changes the faces of one or two
   contacts (a flat face: another one; a curved face may also keep its face and move along
   it); every other contact keeps its face.
2. A candidate is scored by the facet model: the smallest ``epsilon_S`` (Eq 10) of the
   contacts on their candidates' facets, each within its face
   (:func:`~drake_grasp.model.evaluation.face_assignment_residual`, the bounded least squares that
   the best-residual measure solves for one face assignment, or
   :func:`~drake_grasp.model.evaluation.placement_residual` where a facet is the tangent plane of a
   curved face, the one whose normal best opposes the force the other contacts leave).
3. The best candidate (among those within :data:`TIE` of the best: the fewest moved contacts,
   then the least displacement of the contacts that stay) is a relocation if it improves on the current facet-model error (the moment-closure
   behaviour's ``epsilon_MC``) by more than ``margin``. Otherwise, on an object of flat faces,
   the supervisor looks one relocation further: if an assignment two relocations away
   improves by more than ``margin``, the first of the two is the relocation.
4. A relocation places the moved contacts where the candidate's least squares puts them;
   the others stay. A moved contact *slides* when its new face borders its own (or is its
   own curved face) and is *lifted and placed* otherwise; both count.

After the first relocation the supervisor *holds the face choice*. It keeps every contact on
the face it assigned (:meth:`RegraspSupervisor.hold_gradient`: a step that would leave a flat
face stops at its nearest point, so moment closure reaches the facet model's optimum even
where it lies on an edge) and it offsets force closure's strength ``gamma_FC`` by
:data:`HOLD_BIAS` (Luce's rule admits such a priori structure, §3.1.4;
:func:`~drake_grasp.model.composition.offset_activations`), so moment closure alone refines the grasp: force closure's first-harmonic model, whose choice of faces the
relocation has replaced, no longer pulls contacts off them (nor does the share of
curved-surface slopes the improved composition hands to it: on a cylinder it balances the
directions of the rays to the caps' contacts, not their normals, and undoes the relocation).
"""

from __future__ import annotations

import dataclasses
import itertools
from dataclasses import dataclass
from typing import Optional

import numpy as np

from drake_grasp.base.scalar import wrapped_angle
from drake_grasp.model.composition import control_step
from drake_grasp.model.evaluation import RESIDUAL_TOLERANCE, face_assignment_residual, placement_coordinates, placement_residual

#: Offset of force closure's strength while a face choice is held: ``e^HOLD_BIAS`` is 0 in
#: floating point, so ``A_FC = 0`` and ``A_MC = 1``.
HOLD_BIAS = -1e6

#: Candidates within this of the best residual count as ties (the fewest moved contacts wins).
TIE = 1e-9


@dataclass(frozen=True)
class Decision:
    """What :meth:`RegraspSupervisor.decide` decided: a :class:`Relocation` or None, how many
    candidate face assignments it scored (one bounded least-squares problem each, cached or not)
    and how many improving candidates its ``admissible`` predicate refused."""

    relocation: "Relocation | None"
    candidates: int
    refused: int = 0

    @property
    def declined(self) -> bool:
        """No relocation although a candidate improved: every one that did was out of reach
        (the ``admissible`` predicate of :meth:`RegraspSupervisor.decide` refused it)."""
        return self.relocation is None and self.refused > 0

    def counts(self) -> np.ndarray:
        """What it adds to a trial's tally, in the order of
        :attr:`~drake_grasp.model.estimation_types.RegraspRecord.FIELDS`: ``(relocations, moved contacts,
        lifts, slides, candidates)``."""
        moved = () if self.relocation is None else self.relocation.kinds
        return np.array([len(moved) > 0, len(moved), moved.count("lift"), moved.count("slide"),
                         self.candidates], dtype=int)


@dataclass(frozen=True)
class Relocation:
    """A relocation the supervisor decided.

    Attributes:
        contacts: the moved contacts (one or two indices).
        faces: their new faces.
        kinds: ``"slide"`` or ``"lift"`` for each moved contact.
        psi: (n, d) the configuration after the relocation (moved contacts placed, the
            others where they were).
        predicted: the facet-model residual the candidate reaches (two relocations away
            when ``lookahead``).
        current: the facet-model error it improves on.
        lookahead: the first of two relocations.
    """

    contacts: tuple
    faces: tuple
    kinds: tuple
    psi: np.ndarray
    predicted: float
    current: float
    lookahead: bool


@dataclass(frozen=True)
class Candidate:
    """A face assignment :meth:`RegraspSupervisor.decide` may relocate to.

    Attributes:
        moved: the contacts it moves (one or two indices, increasing).
        new: their new faces, in the order of ``moved``.
        faces: the face of every contact under the candidate (a list of n) (``new`` for the moved ones,
            the current face for the others).
        bound: the lower bound of its facet-model residual (:meth:`RegraspSupervisor.force_bound`
            on a curved face, the cached flat-face bound otherwise): candidates are scored in
            the order of their bounds, the fewest moved contacts first among equal bounds.
        placements: the tangent facets of its curved faces
            (:meth:`RegraspSupervisor.placements`), None when all its faces are flat.
        second: the best residual one relocation further (the look-ahead of an object of flat
            faces), None until it is scored.
    """

    moved: tuple
    new: tuple
    faces: tuple
    bound: float
    placements: Optional[object] = None
    second: Optional[float] = None

    @property
    def size(self) -> int:
        """How many contacts the candidate moves."""
        return len(self.moved)


@dataclass(frozen=True)
class Choice:
    """The best candidate :meth:`RegraspSupervisor.decide` has found so far.

    Attributes:
        residual: its facet-model residual (two relocations away for a look-ahead).
        misfit: the distance of the contacts that stay from their places in its optimum (0 for
            a look-ahead), the tie-break after the number of moved contacts.
        relocation: the :class:`Relocation` it makes.
    """

    residual: float
    misfit: float
    relocation: "Relocation"

    @property
    def size(self) -> int:
        """How many contacts it moves."""
        return len(self.relocation.contacts)


class RegraspSupervisor:
    """The supervisor's decision on one object (see the module docstring).

    Scores are cached by the facets they use (a flat face's facet is always the same), so
    the trials of a batch on one object share them.

    Args:
        obj: the object (its :meth:`~drake_grasp.geometry.convex_object.ConvexObject.face_placement`
            and :meth:`~drake_grasp.geometry.convex_object.ConvexObject.adjacent_faces`).
        task_wrench: (m,) task bias ``t`` (default zero).
        margin: the least improvement of the facet-model residual worth a relocation
            (default :data:`~drake_grasp.model.evaluation.RESIDUAL_TOLERANCE`).
        max_moved: contacts a relocation may move (1 or 2).
        excluded_faces: faces no contact is moved onto (e.g. the one a solid rests on, out of a
            hand's reach); contacts already on one may stay.
        least_motion: moved contacts bound for the same face take the candidate's places on it
            in the order that moves them least (a hand's fingers do not cross); the residual is
            the same. Off: the order the candidate's least squares gives.
    """

    def __init__(self, obj, task_wrench=None, margin: float = RESIDUAL_TOLERANCE, max_moved: int = 2,
                 excluded_faces=(), least_motion: bool = False):
        if max_moved not in (1, 2):
            raise ValueError(f"a relocation moves one or two contacts, got max_moved={max_moved!r}")
        if not margin > 0:
            raise ValueError(f"the regrasp margin must be positive, got {margin!r}")
        self.object = obj
        self.task = np.zeros(obj.wrench_dim) if task_wrench is None else np.asarray(task_wrench, dtype=float)
        self.margin = float(margin)
        self.max_moved = int(max_moved)
        self.excluded_faces = frozenset(int(face) for face in excluded_faces)
        self.least_motion = bool(least_motion)
        self.curved = tuple(self._is_curved(face) for face in range(obj.num_faces))
        self._flat_placements = {face: obj.face_placement(face) for face in range(obj.num_faces)
                                 if not self.curved[face]}
        self._flat_scores = {}  # sorted faces -> FacetAssignment (contacts in sorted order)
        self._flat_bounds = {}  # sorted faces -> force bound
        self._neighbours = {}  # sorted faces -> the sorted assignments one relocation away
        self._best_neighbour = {}  # sorted faces -> (residual, assignment, assignments scored)

    def _is_curved(self, face: int) -> bool:
        """A curved face offers a tangent plane only for a given normal direction."""
        try:
            self.object.face_placement(face)
        except ValueError:
            return True
        return False

    # -- the facet model of a candidate --------------------------------------

    def _forces(self, placements):
        """The facet model's constant contact forces (Eq 25, force rows) of ``placements``, (k, d + 1)."""
        c, _ = self.object.placement_wrench(placements)
        return c[:, :self.object.coordinate_dim + 1]

    def force_bound(self, placements) -> float:
        """``|t_f - (1/n) sum_i f_i|^2``: the force rows of ``epsilon_S`` (Eq 10), which on fixed
        facets do not depend on where the contacts are (Eq 25); the moment rows only add to it,
        so it bounds the candidate's residual from below."""
        forces = self._forces(placements)
        rho = self.task[:forces.shape[1]] - forces.mean(axis=0)
        return float(rho @ rho)

    def _flat(self, key):
        """The facet-model optimum of contacts on the sorted flat faces ``key`` (cached)."""
        if key not in self._flat_scores:
            self._flat_scores[key] = face_assignment_residual(self.object, key, self.task)
        return self._flat_scores[key]

    def _flat_bound(self, key) -> float:
        if key not in self._flat_bounds:
            self._flat_bounds[key] = self.force_bound([self._flat_placements[f] for f in key])
        return self._flat_bounds[key]

    def placements(self, psi, faces, moved):
        """The facet of every contact of a candidate: a flat face its plane; a contact staying on
        a curved face the tangent plane at its point; contacts moved onto curved faces tangent
        planes whose inward normals add up to the force the others leave, ``w = n t_f -
        sum_(others) f_i`` (:func:`unit_forces_adding_to`)."""
        obj = self.object
        placements = [None] * len(faces)
        for k, face in enumerate(faces):
            if not self.curved[face]:
                placements[k] = self._flat_placements[face]
            elif k not in moved:
                outward = -np.asarray(obj.inward_normal(obj.coordinates(psi[k])), dtype=float)
                placements[k] = obj.face_placement(face, outward)
        open_contacts = [k for k in range(len(faces)) if placements[k] is None]
        if open_contacts:
            known = [placements[k] for k in range(len(faces)) if placements[k] is not None]
            dim = obj.coordinate_dim + 1
            rows = self._forces(known) if known else np.zeros((0, dim))
            wanted = len(faces) * self.task[:dim] - rows.sum(axis=0)
            fallback = np.asarray(obj.inward_normal(obj.coordinates(psi[open_contacts[0]])), dtype=float)
            for k, force in zip(open_contacts, unit_forces_adding_to(wanted, len(open_contacts), fallback)):
                placements[k] = obj.face_placement(faces[k], -force)
        return placements

    def score(self, psi, faces, moved=(), placements=None):
        """The facet-model optimum ``(residual, psi)`` of the contacts of ``psi`` on ``faces``
        (``moved``: the contacts given new placements; ``placements``: theirs, if known).

        On flat faces the optimum is that of the sorted faces; the contacts that stay on a face
        take the optimum's positions on it nearest them (:func:`nearest_matching`), the moved
        ones the others."""
        faces = tuple(int(f) for f in faces)
        if not any(self.curved[f] for f in faces):
            key = tuple(sorted(faces))
            solved = self._flat(key)
            out = np.empty_like(solved.psi)
            for face in set(faces):
                slots = [i for i, f in enumerate(key) if f == face]
                contacts = [k for k, f in enumerate(faces) if f == face]
                staying = [k for k in contacts if k not in moved]
                order = nearest_matching(self.object, psi[staying], solved.psi[slots])
                taken = [slots[i] for i in order]
                rest = [slot for slot in slots if slot not in taken]
                for k, slot in zip(staying + [k for k in contacts if k in moved], taken + rest):
                    out[k] = solved.psi[slot]
            return solved.residual, out
        if placements is None:
            placements = self.placements(psi, faces, tuple(moved))
        solved = placement_residual(self.object, placements, self.task)
        return solved.residual, solved.psi

    # -- candidates ----------------------------------------------------------

    def candidates(self, faces):
        """``(moved contacts, new faces)`` of every candidate from the contacts' ``faces`` (none onto
        :attr:`excluded_faces`)."""
        n, count = len(faces), self.object.num_faces
        for size in range(1, self.max_moved + 1):
            for moved in itertools.combinations(range(n), size):
                options = [[g for g in range(count)
                            if (g != faces[k] or self.curved[g]) and g not in self.excluded_faces] for k in moved]
                for new in itertools.product(*options):
                    yield moved, tuple(new)

    def _neighbour_assignments(self, key):
        """The sorted face assignments one relocation from the sorted ``key`` (flat faces)."""
        if key not in self._neighbours:
            out = set()
            for moved, new in self.candidates(key):
                out.add(tuple(sorted(_replaced(key, moved, new))))
            out.discard(key)
            self._neighbours[key] = tuple(sorted(out))
        return self._neighbours[key]

    def _best_one_away(self, key):
        """``(residual, assignment, assignments scored)`` of the best assignment one relocation from
        the sorted flat faces ``key``; assignments are scored in the order of their force bounds
        (:meth:`force_bound`) until the bound reaches the best residual found."""
        if key not in self._best_neighbour:
            best, scored = (np.inf, None), []
            for bound, assignment in sorted((self._flat_bound(a), a) for a in self._neighbour_assignments(key)):
                if bound >= best[0]:
                    break
                scored.append(assignment)
                best = min(best, (self._flat(assignment).residual, assignment))
            self._best_neighbour[key] = (best[0], best[1], tuple(scored))
        return self._best_neighbour[key]

    def hold_gradient(self, psi, gradient, held_faces, gain: float) -> np.ndarray:
        """The composite gradient (Eq 36) with the contacts held on their faces.

        Where the step of Eq 37, ``-K_WC gradient``, would take a contact off its held flat
        face, the step is replaced by the one to the face's nearest point
        (:func:`project_onto_face`) and the gradient by ``-step / K_WC``; elsewhere it is
        unchanged. So moment closure converges to the optimum of the facet model on the
        held faces, also where it lies on a face's edge or vertex.

        Args:
            psi: (..., n, d) float contact coordinates.
            gradient: (..., n, d) the composite gradient.
            held_faces: (..., n) ints, each contact's held face (-1: not held).
            gain: ``K_WC``.
        """
        psi, gradient = np.asarray(psi, dtype=float), np.asarray(gradient, dtype=float)
        held_faces = np.asarray(held_faces)
        moved = psi + control_step(gradient, gain)
        flat = np.isin(held_faces, [f for f in range(self.object.num_faces) if not self.curved[f]])
        leaving = flat & (self.object.contact_faces(moved) != held_faces)
        out = gradient.copy()
        for index in zip(*np.nonzero(leaving)):
            target = project_onto_face(self.object, moved[index], self._flat_placements[int(held_faces[index])])
            out[index] = -(target - psi[index]) / gain
        return out

    def kind(self, old_face: int, new_face: int) -> str:
        """``"slide"`` onto a bordering face (or along a curved one), ``"lift"`` otherwise."""
        if new_face == old_face or new_face in self.object.adjacent_faces(old_face):
            return "slide"
        return "lift"

    def decide(self, psi, current_error, admissible=None) -> Decision:
        """The relocation to make from the converged configuration ``psi`` (n, d), if any.

        Candidates are scored in the order of their force bounds (:meth:`force_bound`, the
        fewest moved contacts first among equal bounds), while the bound is below both the
        current error less the margin and the best residual found (ties within :data:`TIE`
        prefer fewer moved contacts).

        Args:
            psi: (n, d) float contact coordinates.
            current_error: the facet-model error there (the moment-closure behaviour's
                ``epsilon_MC``, Eq 26).
            admissible: optional predicate of a candidate :class:`Relocation` (e.g. a hand's
                reach of its fingertip targets): a candidate it refuses is never the decision,
                the best admissible one is (the first admissible one looking ahead); when it
                refuses every improving candidate there is no relocation
                (:attr:`Decision.declined`). None: every candidate is admissible.
        """
        obj = self.object
        psi = np.asarray(psi, dtype=float)
        faces = tuple(int(f) for f in obj.contact_faces(psi))
        current = float(current_error)
        wanted = current - self.margin
        ranked = []
        for moved, new in self.candidates(faces):
            assignment = _replaced(faces, moved, new)
            if any(self.curved[f] for f in assignment):
                placements = self.placements(psi, assignment, moved)
                bound = self.force_bound(placements)
            else:
                placements, bound = None, self._flat_bound(tuple(sorted(assignment)))
            ranked.append(Candidate(moved, new, assignment, bound, placements))
        ranked.sort(key=lambda candidate: (candidate.bound, candidate.size))
        best, consulted, curved_scores, refused = None, set(), 0, 0
        for candidate in ranked:
            if candidate.bound >= wanted or (best is not None and candidate.bound > best.residual + TIE):
                break
            residual, solution = self.score(psi, candidate.faces, candidate.moved, candidate.placements)
            if candidate.placements is None:
                consulted.add(tuple(sorted(candidate.faces)))
            else:
                curved_scores += 1
            # Among ties: the fewest moved contacts, then the least distance of the contacts
            # that stay from their places in the candidate's optimum.
            misfit = sum(obj.direction_distance(psi[k], solution[k])
                         for k in range(len(faces)) if k not in candidate.moved)
            if residual < wanted and (best is None or residual < best.residual - TIE
                                      or (residual <= best.residual + TIE
                                          and (candidate.size, misfit) < (best.size, best.misfit))):
                relocation = self._relocation(psi, faces, candidate.moved, candidate.new, solution, residual,
                                              current, False)
                if admissible is not None and not admissible(relocation):
                    refused += 1
                    continue
                best = Choice(residual, misfit, relocation)
        if best is None and not any(self.curved):
            # No relocation improves: look one relocation further (flat faces, cached scores).
            plans = []
            for candidate in ranked:
                second, _, scored = self._best_one_away(tuple(sorted(candidate.faces)))
                consulted.update(scored)
                plans.append(dataclasses.replace(candidate, second=second))
            for plan in sorted(plans, key=lambda plan: (plan.second, plan.size)):
                if plan.second >= wanted:
                    break
                _, solution = self.score(psi, _replaced(faces, plan.moved, plan.new), plan.moved)
                relocation = self._relocation(psi, faces, plan.moved, plan.new, solution, plan.second, current, True)
                if admissible is None or admissible(relocation):
                    best = Choice(plan.second, 0.0, relocation)
                    break
                refused += 1
        scored = len(consulted) + curved_scores
        return Decision(None if best is None else best.relocation, scored, refused)

    def _relocation(self, psi, faces, moved, new, solution, predicted, current, lookahead) -> Relocation:
        """The :class:`Relocation` of contacts ``moved`` of ``psi`` (on ``faces``) onto faces ``new``
        at the candidate's optimum ``solution`` (with :attr:`least_motion`, the moved contacts bound
        for one face in the order that moves them least)."""
        relocated = psi.copy()
        for k in moved:
            relocated[k] = solution[k]
        if self.least_motion:
            for face in set(new):
                group = [k for k, g in zip(moved, new) if g == face]
                order = nearest_matching(self.object, psi[group], solution[group])
                for k, slot in zip(group, order):
                    relocated[k] = solution[group[slot]]
        kinds = tuple(self.kind(faces[k], g) for k, g in zip(moved, new))
        return Relocation(tuple(int(k) for k in moved), tuple(int(g) for g in new), kinds, relocated,
                          float(predicted), current, lookahead)


# ----------------------------------------------------------------------------
# Holding the contacts on their faces.


def nearest_in_extent(point, extent) -> np.ndarray:
    """The nearest point of the convex hull of the ``extent`` vertices (k, d) to ``point`` (d,):
    a clamp on a segment of the line (d = 1); in the plane of a facet (d = 2) the point itself
    when inside the polygon, else the nearest point of its edges."""
    point, extent = np.asarray(point, dtype=float), np.asarray(extent, dtype=float)
    if extent.shape[1] == 1:
        return np.clip(point, extent.min(axis=0), extent.max(axis=0))
    if len(extent) == 1:
        return extent[0].copy()
    centre = extent.mean(axis=0)
    angles = np.arctan2(extent[:, 1] - centre[1], extent[:, 0] - centre[0])
    ring = extent[np.argsort(angles)]  # counter-clockwise about the centre
    edges = np.roll(ring, -1, axis=0) - ring
    if len(ring) > 2 and np.all(edges[:, 0] * (point[1] - ring[:, 1]) - edges[:, 1] * (point[0] - ring[:, 0]) >= 0):
        return point.copy()
    lengths = np.maximum((edges * edges).sum(axis=1), 1e-300)
    along = np.clip(((point - ring) * edges).sum(axis=1) / lengths, 0.0, 1.0)
    nearest = ring + along[:, None] * edges
    return nearest[np.argmin(((nearest - point) ** 2).sum(axis=1))]


def _on_branch(coordinates, reference) -> np.ndarray:
    """Float coordinates (d,) naming the direction of ``coordinates`` on the branch of ``reference``
    (``(theta + pi, pi - phi)`` past a pole) with every angle within pi of ``reference``'s."""
    coordinates, reference = np.asarray(coordinates, dtype=float).copy(), np.asarray(reference, dtype=float)
    if len(reference) == 2 and np.cos(reference[1]) < 0.0:
        coordinates = np.array([coordinates[0] + np.pi, np.pi - coordinates[1]])
    return reference + wrapped_angle(coordinates - reference)


def project_onto_face(obj, coordinates, placement) -> np.ndarray:
    """The coordinates (d,) of the point of the flat face of ``placement`` nearest (in its surface
    coordinates) the point its plane meets the ray of ``coordinates`` (d,), on their branch."""
    coordinates = np.asarray(coordinates, dtype=float)
    r = obj.ray_surface_coordinates(coordinates, placement)
    inside = nearest_in_extent(r, placement.extent)
    return _on_branch(placement_coordinates(obj, placement, inside), coordinates)


def nearest_matching(obj, points, slots) -> tuple:
    """The distinct ``slots`` (k, d) nearest the ``points`` (j, d), j <= k: the tuple of slot
    indices, one per point, of least total
    :meth:`~drake_grasp.geometry.convex_object.ConvexObject.direction_distance` on ``obj`` (every
    assignment is tried; a face holds a few contacts)."""
    points, slots = np.asarray(points, dtype=float), np.asarray(slots, dtype=float)
    if len(points) == 0:
        return ()
    cost = np.array([[obj.direction_distance(p, q) for q in slots] for p in points])
    return min(itertools.permutations(range(len(slots)), len(points)),
               key=lambda order: sum(cost[i, j] for i, j in enumerate(order)))


def unit_forces_adding_to(wanted, count: int, fallback) -> list:
    """``count`` (1 or 2) unit vectors whose sum is as near ``wanted`` (k,) as unit vectors allow.

    One: ``w / |w|``. Two: ``w / |w|`` turned by ``+-beta``, ``cos beta = min(1, |w| / 2)``, in
    the plane of ``w`` and a horizontal perpendicular (``z x w``; the y axis in the plane
    before a turn of a quarter). Where ``w = 0``, ``fallback`` (and its opposite).
    """
    wanted = np.asarray(wanted, dtype=float)
    length = float(np.linalg.norm(wanted))
    if length == 0.0:
        unit = np.asarray(fallback, dtype=float) / np.linalg.norm(fallback)
        return [unit, -unit][:count]
    unit = wanted / length
    if count == 1:
        return [unit]
    if len(unit) == 2:
        side = np.array([-unit[1], unit[0]])
    else:
        side = np.cross([0.0, 0.0, 1.0], unit)
        if np.linalg.norm(side) < 1e-9:
            side = np.array([1.0, 0.0, 0.0])
        side /= np.linalg.norm(side)
    cos_beta = min(1.0, 0.5 * length)
    sin_beta = float(np.sqrt(1.0 - cos_beta * cos_beta))
    return [cos_beta * unit + sin_beta * side, cos_beta * unit - sin_beta * side]


def _replaced(faces, moved, new) -> list:
    """``faces`` with contact ``moved[i]`` on ``new[i]``."""
    out = list(faces)
    for k, g in zip(moved, new):
        out[k] = g
    return out
