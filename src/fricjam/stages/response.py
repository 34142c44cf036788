"""Quasistatic response to compression and shear
(docs/model.md#response-to-compression-and-shear; ``fricjam response``).

For each packing (status ``ok``, mechanically stable):

1. the reference state: every size scaled so that ``phi`` grows by ``dphi0`` (default 1e-6),
   then relaxed; its rattlers (the stability file's rule) and its modes
   (``analysis.modes.ModeAnalysis``);
2. (a) isotropic compression: ``steps`` increments of ``phi`` adding up to ``total``
   (default 1e-8), relaxing after each; (b) simple shear from the reference: ``steps``
   strain increments adding up to ``total``, each an affine shift ``x += d_gamma * y`` plus
   the Lees-Edwards offset ``d_gamma * L``, relaxing after each;
3. the deformation vector ``dD = D - D0`` over the non-rattlers' generalized coordinates
   (displacements accumulated by minimum image, so unwrapped; rotations as ``s dtheta``),
   with its mean translation removed (the two zero modes), and the overlaps
   ``O_j = (m_j . dD)**2 / |dD|**2`` with the reference modes.

The box is fixed and the disks grow, so the compression ``dD`` is the non-affine motion
alone, while the shear ``dD`` holds the affine field ``d_gamma * y`` too
(docs/model.md#response-to-compression-and-shear: ``D - D0`` of the positions).

Relaxations use the model's default minimizer of the quench (FIRE for GA and
frictionless) with ``ftol`` (default 1e-8: the largest generalized force below ``ftol``
times ``sqrt(2V/N)/sigma_mean``), 100 times tighter than the quench, because the
perturbation forces are themselves tiny (the test against linear response: ``dD`` within
1e-4 of ``H^+ dF`` at this tolerance). A relaxation that hits ``max_steps`` marks the packing
``not_converged``. CS is not supported: its history makes the response path dependent.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from ._common import (check_inputs, flat_variables, stage_attributes, state_particles,
                      status_variable)

STAGE = "response"
RESPONSE_STATUSES = ("ok", "not_analysed", "not_converged", "non_finite")
KINDS = ("compression", "shear")


@dataclass(frozen=True)
class ResponseParameters:
    """Reference compression, perturbation size and relaxation tolerance."""

    dphi0: float = 1e-6
    total: float = 1e-8
    steps: int = 10
    ftol: float = 1e-8
    max_steps: int = 2_000_000

    def validate(self) -> None:
        for name in ("dphi0", "total", "ftol"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be a positive number, got {value!r}")
        for name in ("steps", "max_steps"):
            if int(getattr(self, name)) < 1:
                raise ValueError(f"{name} must be >= 1, got {getattr(self, name)!r}")


class _Relaxer:
    """Relaxation of one packing state in place, tracking unwrapped displacements."""

    def __init__(self, model: str, state, params: ResponseParameters):
        from ..minimize import rotational_masses
        from ..models import get_model
        from ..protocol import QuenchParameters, relaxation_settings

        self.model = model
        self.box = float(state.box_length)
        self.x = np.array(state.x, dtype=float)
        self.y = np.array(state.y, dtype=float)
        self.th = np.array(state.theta, dtype=float)
        self.s = np.array(state.outer_radius, dtype=float)
        self.rim = np.array(state.rim_radius, dtype=float)
        self.asp = np.array(state.asperity_radius, dtype=float)
        self.core = np.array(state.core_radius, dtype=float)
        self.nasp = np.ascontiguousarray(state.n_asperities, dtype=np.int64)
        self.offset = 0.0
        mu = float(state.mu) if get_model(model).asperities else 0.0
        # vtol far below any state: only the force criterion stops a relaxation
        self.settings = relaxation_settings(QuenchParameters(
            ftol=params.ftol, vtol=1e-300, max_steps=params.max_steps), model)
        self.mass_r = rotational_masses(state_particles(state), model, mu)
        n = self.x.size
        self.disp = np.zeros((3, n))  # unwrapped dx, dy, s dtheta since the start

    def scale(self, factor: float) -> None:
        """Grow every size by ``factor`` (rotations keep ``theta``)."""
        self.s *= factor
        self.rim *= factor
        self.asp *= factor
        self.core *= factor

    def shear(self, d_gamma: float) -> None:
        """Affine shift ``x += d_gamma * y`` and the matching Lees-Edwards offset."""
        shift = d_gamma * self.y
        self.x += shift
        self.disp[0] += shift
        self.offset += d_gamma * self.box

    def relax(self) -> bool:
        """Relax in place; False when the relaxation hit its cap or left non-finite values."""
        from ..geometry import minimum_image_array
        from ..minimize import CONVERGED, ZERO_ENERGY, Shapes, relax_state

        x0, y0, th0 = self.x.copy(), self.y.copy(), self.th.copy()
        shapes = Shapes(self.s, self.rim, self.asp, self.nasp, self.core)
        outcome = relax_state(self.model, shapes, self.x, self.y, self.th, self.settings,
                              self.mass_r, self.box, self.offset).outcome
        dx, dy = minimum_image_array(self.x - x0, self.y - y0, self.box, self.offset)
        self.disp[0] += dx
        self.disp[1] += dy
        self.disp[2] += self.s * (self.th - th0)
        return outcome in (CONVERGED, ZERO_ENERGY) and bool(np.all(np.isfinite(self.x)))

    def state(self, template):
        """A copy of ``template`` (an ``io.PackingState``) at the current coordinates."""
        from dataclasses import replace

        return replace(template, x=self.x.copy(), y=self.y.copy(), theta=self.th.copy(),
                       outer_radius=self.s.copy(), rim_radius=self.rim.copy(),
                       asperity_radius=self.asp.copy(), core_radius=self.core.copy())


def deformation_vector(disp: np.ndarray, nonrattlers: np.ndarray, dofs: int) -> np.ndarray:
    """``dD`` over the non-rattlers, rows ``dofs * index + (x, y[, u])``, with the mean
    translation removed. ``disp``: ``(3, N)`` displacements ``(dx, dy, s dtheta)``."""
    d = disp[:dofs, nonrattlers].copy()
    d[0] -= d[0].mean()
    d[1] -= d[1].mean()
    return d.T.ravel()


def mode_overlaps(vectors: np.ndarray, d: np.ndarray) -> np.ndarray:
    """``O_j = (m_j . dD)**2 / |dD|**2`` for unit eigenvectors in the columns of ``vectors``."""
    norm2 = float(d @ d)
    if not norm2 > 0:
        return np.full(vectors.shape[1], math.nan)
    return (vectors.T @ d) ** 2 / norm2


def reference_state(model: str, state, params: ResponseParameters, phi: float):
    """The relaxed reference: ``state`` with every size scaled so that ``phi -> phi +
    dphi0``. Returns ``(reference_state, converged)``."""
    relaxer = _Relaxer(model, state, params)
    relaxer.scale(math.sqrt((phi + params.dphi0) / phi))
    ok = relaxer.relax()
    return relaxer.state(state), ok


def perturb(model: str, reference, kind: str, params: ResponseParameters, phi: float):
    """Displacements ``(3, N)`` of the quasistatic perturbation ``kind`` of the reference
    (packing fraction ``phi``, already compressed by ``dphi0``) and whether it converged."""
    if kind not in KINDS:
        raise ValueError(f"kind must be one of {KINDS}, got {kind!r}")
    relaxer = _Relaxer(model, reference, params)
    step = params.total / params.steps
    ok = True
    current = phi
    for _ in range(params.steps):
        if kind == "compression":
            relaxer.scale(math.sqrt((current + step) / current))
            current += step
        else:
            relaxer.shear(step)
        ok = relaxer.relax() and ok
        if not ok:
            break
    return relaxer.disp, ok


PER_MODE = {
    "mode_packing": {"long_name": "packing index of the mode", "units": "1"},
    "omega": {"long_name": "frequency of the reference state's mode", "units": "1",
              "reduced_units": "eps^1/2 L-1"},
    "positive": {"long_name": "eigenvalue > eigen_tolerance * largest (1) or not (0)",
                 "units": "1"},
    "rotational": {"long_name": "rotational content R of the mode", "units": "1"},
    "overlap_compression": {"long_name": "O_j = (m_j . dD)^2 / |dD|^2 after compression",
                            "units": "1"},
    "overlap_shear": {"long_name": "O_j = (m_j . dD)^2 / |dD|^2 after shear", "units": "1"},
}


def check_model(packing_ds) -> None:
    """``ValueError`` unless the packing file holds quench packings of a model whose response
    is path independent (not CS, whose springs carry history)."""
    from ..models import get_model

    model = get_model(packing_ds.attrs.get("model"))
    if model.history:
        raise ValueError(f"the response stage supports ga and frictionless packings, not "
                         f"{model.name}")
    if "shear_strain" in packing_ds and np.any(packing_ds["shear_strain"].values != 0):
        raise ValueError("the response stage starts from quench packings (shear_strain 0)")


def response_dataset(packing_ds, stability_ds, params: ResponseParameters = ResponseParameters(),
                     *, command: str | None = None, progress=None):
    """The response dataset of a packing file and its stability file.

    Per packing: ``response_status`` (flag: ``RESPONSE_STATUSES``), ``n_nonrattlers`` (of the
    reference), ``norm_compression``, ``norm_shear`` (``|dD|``). Flat ``mode`` dimension
    (``PER_MODE``), the reference modes of analysed packings by ascending eigenvalue.
    """
    import xarray as xr

    from .. import io
    from ..analysis import ContactSummary
    from ..analysis.modes import ModeAnalysis, dofs_of

    params.validate()
    model = check_inputs(packing_ds, stability_ds)
    check_model(packing_ds)
    dofs = dofs_of(model)
    tolerance = float(stability_ds.attrs.get("eigen_tolerance", 1e-12))
    rule = str(stability_ds.attrs.get("rattler_rule", "constraints"))
    count = packing_ds.sizes["packing"]
    statuses = io.status_names(packing_ds)
    stable = np.asarray(stability_ds["mechanically_stable"].values).astype(bool)
    phis = np.asarray(packing_ds["phi"].values, dtype=float)

    status = np.full(count, RESPONSE_STATUSES.index("not_analysed"), np.int8)
    n_kept = np.full(count, -1, np.int32)
    norms = {kind: np.full(count, math.nan) for kind in KINDS}
    columns = {name: [] for name in PER_MODE}
    for k in range(count):
        if statuses[k] == "ok" and stable[k]:
            status[k] = RESPONSE_STATUSES.index(
                _respond(model, io.packing_state(packing_ds, k), phis[k], params, rule,
                         tolerance, dofs, k, n_kept, norms, columns, ContactSummary,
                         ModeAnalysis))
        if progress is not None:
            progress(k)

    dtypes = {"mode_packing": np.int32, "positive": np.int8}
    data_vars = {
        **status_variable(packing_ds),
        "response_status": (("packing",), status, {
            "long_name": "outcome of the response stage", "units": "1",
            "flag_values": np.arange(len(RESPONSE_STATUSES), dtype=np.int8),
            "flag_meanings": " ".join(RESPONSE_STATUSES)}),
        "n_nonrattlers": (("packing",), n_kept, {"long_name": "non-rattlers N' of the "
                                                 "reference state", "units": "1"}),
    }
    for kind in KINDS:
        data_vars[f"norm_{kind}"] = (("packing",), norms[kind], {
            "long_name": f"|dD| after {kind} (mean translation removed)", "units": "1",
            "reduced_units": "L"})
    data_vars.update(flat_variables(columns, PER_MODE, "mode", dtypes))
    ds = xr.Dataset(data_vars, coords={"packing": packing_ds["packing"]})
    line = io.history_line(command or f"fricjam.stages.response.response_dataset({params!r})")
    ds.attrs.update(stage_attributes(
        packing_ds, stability_ds, line,
        title=f"fricjam {model} packings: response to compression and shear", stage=STAGE,
        eigen_tolerance=tolerance, rattler_rule=rule, dofs=dofs,
        **{f"response_{name}": value for name, value in asdict(params).items()},
        mode_layout="flat: entry m is a mode of the reference state of packing "
                    "mode_packing[m], by ascending eigenvalue"))
    return ds


def _respond(model, state, phi, params, rule, tolerance, dofs, k, n_kept, norms, columns,
             ContactSummary, ModeAnalysis) -> str:
    """Response of packing ``k``; fills the output arrays and returns its status name."""
    reference, ok = reference_state(model, state, params, phi)
    if not ok:
        return "not_converged"
    if not np.all(np.isfinite(reference.x)):
        return "non_finite"
    summary = ContactSummary().compute(model, reference, rule=rule)
    modes = ModeAnalysis(tolerance).compute(model, reference, summary.rattlers,
                                            bonds=summary.bonds)
    overlaps = {}
    for kind in KINDS:
        disp, ok = perturb(model, reference, kind, params, phi + params.dphi0)
        if not ok:
            return "not_converged"
        d = deformation_vector(disp, modes.nonrattlers, dofs)
        norms[kind][k] = math.sqrt(float(d @ d))
        overlaps[kind] = mode_overlaps(modes.vectors, d)
    n_kept[k] = summary.n_nonrattlers
    size = modes.eigenvalues.size
    columns["mode_packing"].append(np.full(size, k, np.int32))
    columns["omega"].append(modes.omega)
    columns["positive"].append(modes.positive.astype(np.int8))
    columns["rotational"].append(modes.rotational)
    for kind in KINDS:
        columns[f"overlap_{kind}"].append(overlaps[kind])
    return "ok"
