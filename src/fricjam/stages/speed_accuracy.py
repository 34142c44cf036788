"""Speed against accuracy on ensembles (``results/speed_accuracy/ensemble.csv``,
``figs/speed_accuracy.pdf``; study file ``config/speed_accuracy.yaml``).

A quench is chaotic: the same seed under two settings gives two different packings, so a
setting is judged by how far its *ensemble averages* move from those of the default
setting (the paper's protocol), never packing by packing. Every *arm* (a setting, or a
simpler model, at one point ``(model, N, Na, mu)``) is an independent sample: its seed is
derived from the study seed and the whole arm key (``arm_seed``), so no two arms share a
random stream.

``plan_study(study)`` turns the study file into arms and comparisons:

- for every point and every setting that applies to its model, the arm ``(setting, point)``
  compared with ``(default, point)``; settings are ``protocol`` changes (cheaper or other
  methods), the ``strict`` one (shows whether the default is converged) and ``control``
  ones, null controls whose ensembles must be the same (a ``differs`` there means the
  comparison is wrong, not the engine);
- for every ``fidelity`` entry and ``mu``, the default arm of a simpler model (another
  ``Na``, or frictionless disks) compared with the default arm of the entry's ``against``
  point at the same ``mu``.

``ensemble`` is the whole study from its files (``fricjam speed-accuracy ensemble``,
``fricjam.speed_accuracy``): the plan, the arms whose files are missing (an error, or left
out of a study still running), every arm read and the table; ``summary_document`` is its
Markdown summary with every row.

``arm_values`` reads one arm's packing and contacts files into per-packing values;
``ensemble_rows`` makes one row per comparison and observable (``OBSERVABLES``):
means over the *kept* packings (status ``ok`` and mechanically stable) of each arm, their
difference with the combined standard error, ``z``, the two-sample Kolmogorov-Smirnov
p-value on ``phi_J``, the share of lost packings (every other one), the median CPU seconds
and mean force evaluations per packing, and a verdict: the table is one family of
``fricjam.statistics.judge`` (the Holm correction over every row).
"""

from __future__ import annotations

import math
import os
import zlib
from dataclasses import dataclass
from typing import Callable, ClassVar, Mapping, Sequence

import numpy as np

from .. import statistics
from ..models import get_model
from ..statistics import value_error_text
from ._common import read_source
from ._markdown import table as markdown_table

#: Observables compared, with their long names; ``nu`` only where both models are
#: isostatic (GA, frictionless), ``p_xi_top`` only where both have friction.
OBSERVABLES = {
    "phi": "<phi_J>",
    "z_pp": "<z_pp>",
    "rattler_fraction": "<Nr/N>",
    "p_xi_top": "share of contacts in the last A(xi) bin (the xi = 1 peak)",
    "nu": "<nu>",
    "lost_fraction": "share of packings lost (status not ok, or unstable)",
}
#: Kinds of comparison: protocol settings, the strict arm, null controls, simpler models.
KINDS = ("protocol", "strict", "control", "fidelity")
#: Columns of ``ensemble.csv``, in order.
COLUMNS = ("model", "N", "Na", "mu", "setting", "kind", "arm_model", "arm_Na", "observable",
           "packings", "kept", "reference_packings", "reference_kept", "reference_mean",
           "mean", "difference", "se", "z", "p", "p_holm", "ks_p", "resolution",
           "detectable", "verdict", "cpu_s_median", "reference_cpu_s_median", "speedup",
           "force_evaluations_mean", "lost_fraction")


@dataclass(frozen=True)
class StudyArm:
    """One ensemble of a side study: ``packings`` packings of its ``variant`` (a protocol
    setting, a GA reading) at ``(model, N, Na, mu)`` (``Na = 0`` without asperities,
    ``mu = 0`` for frictionless disks) from root seed ``seed``; ``STUDY`` is the study's
    folder under ``results/``."""

    STUDY: ClassVar[str] = ""
    variant: str
    model: str
    N: int
    Na: int
    mu: float
    seed: int
    packings: int

    @property
    def key(self) -> tuple:
        return (self.variant, self.model, self.N, self.Na, self.mu)

    def path(self, stage: str) -> str:
        """``results/{STUDY}/{stage}/{variant}/{model}/N{N}_Na{Na}_mu{mu}/seed{seed}.nc``
        (``stage``: packings, stability or contacts)."""
        return (f"results/{self.STUDY}/{stage}/{self.variant}/{self.model}/"
                f"N{self.N}_Na{self.Na}_mu{self.mu:g}/seed{self.seed}.nc")


@dataclass(frozen=True)
class Arm(StudyArm):
    """An arm of the speed-accuracy study: its variant is a protocol ``setting``."""

    STUDY: ClassVar[str] = "speed_accuracy"

    @property
    def setting(self) -> str:
        return self.variant


@dataclass(frozen=True)
class Pairing:
    """``arm`` against ``reference`` (the default setting's arm), named ``name``."""

    name: str
    kind: str
    arm: Arm
    reference: Arm


@dataclass(frozen=True)
class StudyPlan:
    arms: tuple[Arm, ...]
    pairings: tuple[Pairing, ...]

    def restricted(self, keys) -> "StudyPlan":
        """The plan of the arms with these keys and the pairings between them (a study
        still running)."""
        keys = set(keys)
        return StudyPlan(tuple(a for a in self.arms if a.key in keys),
                         tuple(c for c in self.pairings
                               if c.arm.key in keys and c.reference.key in keys))


def arm_seed(study_seed: int, setting: str, model: str, N: int, Na: int, mu: float) -> int:
    """The root seed of one arm: a CRC-32 of the study seed and the arm key, the same
    whatever the order of the study file (``plan_study`` refuses a plan in which two arms
    would share one)."""
    return zlib.crc32(f"{study_seed}/{setting}/{model}/{N}/{Na}/{mu:g}".encode())


def scaled_count(count: int, scale: float) -> int:
    """``count`` packings of a study multiplied by its ``scale``: at least 2 (a spread)."""
    return max(2, int(round(count * scale)))


def plan_study(study: Mapping) -> StudyPlan:
    """Arms and comparisons of a validated study file (module docstring).

    An arm requested twice (a fidelity reference that is also a point) gets the larger
    count; packing ``k`` of a seed does not depend on the count, so nothing is made twice.
    ``scale`` multiplies every count (at least 2 per arm).
    """
    default = study["default"]
    settings = study["settings"]
    if default not in settings:
        raise ValueError(f"default setting {default!r} is not among the settings "
                         f"({', '.join(settings)})")
    scale = float(study.get("scale", 1.0))
    counts: dict[tuple, int] = {}

    def want(setting, model, N, Na, mu, count) -> tuple:
        key = (setting, model, int(N), int(Na), float(mu))
        counts[key] = max(counts.get(key, 0), scaled_count(int(count), scale))
        return key

    def point_na(spec) -> int:
        return spec.get("Na", 0) if get_model(spec["model"]).asperities else 0

    pairs = []
    for point in study["points"]:
        model = point["model"]
        Na = point_na(point)
        mus = point.get("mu", [0.0]) if get_model(model).friction else [0.0]
        count = point.get("packings", study["packings"])
        for mu in mus:
            reference = want(default, model, point["N"], Na, mu, count)
            for name, options in settings.items():
                if name == default or model not in options["models"]:
                    continue
                cap = options.get("max_packings", {}).get(model, count)
                arm = want(name, model, point["N"], Na, mu, min(count, cap))
                pairs.append((name, options["kind"], arm, reference))
    for name, entry in study.get("fidelity", {}).items():
        against = entry["against"]
        for mu in entry["mu"]:
            own_mu = mu if get_model(entry["model"]).friction else 0.0
            arm = want(default, entry["model"], entry["N"], point_na(entry), own_mu,
                       entry["packings"])
            reference = want(default, against["model"], entry["N"], point_na(against), mu,
                             entry["packings"])
            pairs.append((name, "fidelity", arm, reference))
    arms = {key: Arm(*key, seed=arm_seed(study["seed"], *key), packings=count)
            for key, count in sorted(counts.items())}
    if len({arm.seed for arm in arms.values()}) < len(arms):
        raise ValueError(f"seed: two arms get one root seed from seed {study['seed']}; "
                         "choose another study seed")
    pairings = tuple(Pairing(name, kind, arms[a], arms[r]) for name, kind, a, r in pairs)
    return StudyPlan(tuple(arms.values()), pairings)


def arm_values(packings, contacts, xi_bins: int = 50) -> dict[str, np.ndarray]:
    """Per-packing values of one arm from its packing and contacts datasets:
    ``aggregate.kept_values`` of the ``OBSERVABLES`` but ``lost_fraction``."""
    from .aggregate import kept_values

    return kept_values(packings, contacts,
                       [name for name in OBSERVABLES if name != "lost_fraction"], xi_bins)


def _applies(observable: str, pairing: Pairing) -> bool:
    models = [get_model(pairing.arm.model), get_model(pairing.reference.model)]
    if observable == "nu":
        return all(m.isostatic for m in models)
    if observable == "p_xi_top":
        return all(m.friction for m in models)
    return True


def _comparison(observable: str, arm: dict, ref: dict,
                resolution: float) -> statistics.Comparison:
    if observable == "lost_fraction":
        n_arm, n_ref = arm["kept"].size, ref["kept"].size
        return statistics.compare_shares(observable, int(n_ref - ref["kept"].sum()), n_ref,
                                         int(n_arm - arm["kept"].sum()), n_arm, resolution)
    return statistics.compare_means(observable, ref[observable], arm[observable], resolution)


def _row(pairing: Pairing, c: statistics.Comparison, arm: dict, ref: dict) -> dict:
    a, r = pairing.arm, pairing.reference
    n_arm, n_ref = arm["kept"].size, ref["kept"].size
    lost_arm = int(n_arm - arm["kept"].sum())
    ks_p = (statistics.distribution_p(ref["phi"], arm["phi"]) if c.quantity == "phi"
            else math.nan)
    cpu, cpu_ref = float(np.median(arm["cpu_time_s"])), float(np.median(ref["cpu_time_s"]))
    return {
        "model": r.model, "N": r.N, "Na": r.Na, "mu": r.mu, "setting": pairing.name,
        "kind": pairing.kind, "arm_model": a.model, "arm_Na": a.Na,
        "observable": c.quantity, "packings": n_arm, "kept": int(arm["kept"].sum()),
        "reference_packings": n_ref, "reference_kept": int(ref["kept"].sum()),
        "reference_mean": c.mean_a, "mean": c.mean_b, "difference": c.difference,
        "se": c.se, "z": c.z, "p": c.p, "p_holm": c.p_adjusted, "ks_p": ks_p,
        "resolution": c.resolution, "detectable": c.detectable,
        "verdict": c.verdict, "cpu_s_median": cpu, "reference_cpu_s_median": cpu_ref,
        "speedup": cpu_ref / cpu if cpu > 0 else math.nan,
        "force_evaluations_mean": float(np.mean(arm["n_force_evaluations"])),
        "lost_fraction": lost_arm / n_arm if n_arm else math.nan,
    }


def ensemble_rows(plan: StudyPlan, values: Mapping[tuple, dict],
                  resolution: Mapping[str, float], alpha: float = 0.05) -> list[dict]:
    """One row (``COLUMNS``) per pairing of ``plan`` and observable that applies to both
    of its models; ``values``: arm key -> ``arm_values``; ``resolution``: observable -> the
    difference the study calls negligible. The whole table is one family of
    ``statistics.judge`` (Holm over every row: ``p_holm``, then the verdict); the KS
    p-value on ``phi_J`` is reported beside it, not judged."""
    missing = [name for name in OBSERVABLES if name not in resolution]
    if missing:
        raise ValueError(f"resolution: no value for the observable {missing[0]!r}")
    pairs = [(c, name) for c in plan.pairings for name in OBSERVABLES if _applies(name, c)]
    judged = statistics.judge([_comparison(name, values[c.arm.key], values[c.reference.key],
                                           resolution[name]) for c, name in pairs], alpha)
    return [_row(c, comparison, values[c.arm.key], values[c.reference.key])
            for (c, _), comparison in zip(pairs, judged)]


def missing_files(plan: StudyPlan, root="") -> dict[tuple, str]:
    """Arm key -> the first of its packing and contacts files that does not exist, for
    every arm of ``plan`` that misses one (paths ``Arm.path`` under the folder ``root``)."""
    missing = {}
    for arm in plan.arms:
        for stage in ("packings", "contacts"):
            path = os.path.join(root, arm.path(stage))
            if not os.path.isfile(path):
                missing.setdefault(arm.key, path)
    return missing


@dataclass
class Ensemble:
    """An ensemble table (``rows``, ``COLUMNS``) with what it covers: ``comparisons`` of
    the ``planned`` ones, between ``arms`` arms, ``missing`` arms left out."""

    rows: list[dict]
    arms: int
    comparisons: int
    planned: int
    missing: int

    @property
    def partial(self) -> str:
        """What a study still running left out, or ``""``."""
        if not self.missing:
            return ""
        return (f"partial: {self.comparisons} of {self.planned} comparisons, {self.missing} "
                "arms missing")

    def describe(self) -> str:
        return f"{len(self.rows)} rows, {self.comparisons} comparisons of {self.arms} arms"


def ensemble(study: Mapping, xi_bins: int = 50, available: bool = False, root="",
             read: Callable = read_source,
             note: Callable[[str], None] | None = None) -> Ensemble:
    """The ensemble table of a validated study file from the files of its arms under the
    folder ``root`` (``plan_study``, ``arm_values``, ``ensemble_rows``).

    Every file is looked for before any is read: a missing one is a ``ValueError``, or
    with ``available`` its arm and the comparisons it is in are left out (``note(text)``
    hears how many, then of every arm read). ``read(path, stage)`` reads a file. Any fault
    of the study file or the files is a ``ValueError``.
    """
    try:
        plan = plan_study(study)
    except (KeyError, TypeError, ValueError) as err:
        raise ValueError(repr(err)) from None  # the repr names the key or type at fault
    missing = missing_files(plan, root)
    if missing and not available:
        key, path = next(iter(missing.items()))
        raise ValueError(f"arm {key[0]} {key[1]} N={key[2]} Na={key[3]} mu={key[4]:g}: "
                         f"no such file: {path}")
    compared = plan.restricted(a.key for a in plan.arms if a.key not in missing)
    table = Ensemble([], len(compared.arms), len(compared.pairings), len(plan.pairings),
                     len(missing))
    if table.partial and note is not None:
        note(table.partial)
    values = {}
    for number, arm in enumerate(compared.arms, 1):
        packings = read(os.path.join(root, arm.path("packings")), "packing")
        contacts_path = os.path.join(root, arm.path("contacts"))
        try:
            values[arm.key] = arm_values(packings, read(contacts_path, "contacts"), xi_bins)
        except ValueError as err:
            raise ValueError(f"{contacts_path}: {err}") from None
        if note is not None:
            note(f"{number}/{len(compared.arms)} arms read")
    try:
        table.rows = ensemble_rows(compared, values, study["resolution"], study["alpha"])
    except KeyError as err:
        raise ValueError(str(err)) from None
    return table


def summary_document(study: Mapping, table: Ensemble) -> str:
    """``ensemble.md``: when and by what the table was written, the study's hash, the
    verdicts per kind and what was left out, the summary and every row."""
    import datetime

    from .. import __version__, io

    stamp = datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")
    head = (f"# Speed against accuracy on ensembles\n\nWritten {stamp} by fricjam "
            f"{__version__}, study hash {io.config_hash(study)}; verdicts per kind: "
            f"{verdict_counts(table.rows)}" + (f"; {table.partial}" if table.partial else ""))
    return "\n\n".join([head, summary_markdown(table.rows), "## Every row",
                         rows_markdown(table.rows)]) + "\n"


def read_ensemble(path) -> list[dict]:
    """The rows of an ``ensemble.csv`` with numbers as numbers."""
    from .. import io

    return io.read_rows(path, ("model", "setting", "kind", "arm_model", "observable",
                               "verdict"), "an ensemble table", "observable")


def cheapest_same(rows: Sequence[dict]) -> list[dict]:
    """Per ``(kind group, observable)``: the settings (protocol, strict, control) or simpler
    models (fidelity) that are ``same`` at every point where they were compared, with
    their smallest and largest speedup. Rows: ``observable``, ``group`` (``settings`` or
    ``models``), ``name``, ``points``, ``same``, ``differs``, ``not_resolved``,
    ``speedup_min``, ``speedup_max``, sorted by observable, then fewest points lost."""
    table: dict[tuple, dict] = {}
    for row in rows:
        group = "models" if row["kind"] == "fidelity" else "settings"
        key = (row["observable"], group, row["setting"])
        entry = table.setdefault(key, {"observable": key[0], "group": group, "name": key[2],
                                       "points": 0, "same": 0, "differs": 0,
                                       "not_resolved": 0, "speedups": []})
        entry["points"] += 1
        entry[row["verdict"].replace(" ", "_")] += 1
        entry["speedups"].append(row["speedup"])
    out = []
    for entry in table.values():
        speedups = [s for s in entry.pop("speedups") if math.isfinite(s)]
        entry["speedup_min"] = min(speedups) if speedups else math.nan
        entry["speedup_max"] = max(speedups) if speedups else math.nan
        out.append(entry)
    order = {name: k for k, name in enumerate(OBSERVABLES)}
    out.sort(key=lambda e: (order.get(e["observable"], 99), e["group"], -e["same"],
                            e["differs"], e["name"]))
    return out


def _fmt(value, digits=3) -> str:
    return "-" if not (isinstance(value, float) and math.isfinite(value)) else f"{value:.{digits}g}"


#: Packings per arm a setting needs before the study offers it for large studies.
OFFER_PACKINGS = 256


def same_everywhere(rows: Sequence[dict]) -> list[tuple[str, int, float]]:
    """``(setting, smallest arm, smallest speedup)`` of every protocol setting that is
    ``same`` for every observable at every point where it was compared."""
    by_setting: dict[str, list[dict]] = {}
    for row in rows:
        if row["kind"] == "protocol":
            by_setting.setdefault(row["setting"], []).append(row)
    return [(name, int(min(r["packings"] for r in chosen)),
             min(r["speedup"] for r in chosen))
            for name, chosen in sorted(by_setting.items())
            if all(r["verdict"] == "same" for r in chosen)]


def summary_markdown(rows: Sequence[dict]) -> str:
    """The answer per observable, as Markdown: for protocol settings and for simpler
    models, how many of the points each is ``same``, ``not resolved`` or ``differs`` at,
    and its CPU speedup over the default (median CPU s per packing, smallest to largest
    over the points); then the cheapest setting and simplest model that are ``same``
    at every point."""
    entries = cheapest_same(rows)
    lines = markdown_table(
        ["observable", "setting or model", "points", "same", "not resolved", "differs",
         "speedup"],
        [[e["observable"], e["name"], e["points"], e["same"], e["not_resolved"], e["differs"],
          f"{_fmt(e['speedup_min'], 2)}-{_fmt(e['speedup_max'], 2)}"] for e in entries])
    lunches = same_everywhere(rows)
    offered = [f"{name} (x{_fmt(speedup, 2)})" for name, smallest, speedup in lunches
               if smallest >= OFFER_PACKINGS]
    lines += ["", "Protocol settings `same` for every observable at every point: "
              + (", ".join(f"{name} (x{_fmt(speedup, 2)}, arms of {smallest} or more)"
                           for name, smallest, speedup in lunches) or "none")
              + f"; with at least {OFFER_PACKINGS} packings per arm, offered for large "
              f"studies: {', '.join(offered) or 'none'}."]
    lines += ["", "Same at every point, per observable (fastest first):", ""]
    for observable in OBSERVABLES:
        for group, label in (("settings", "settings"), ("models", "simpler models")):
            same = sorted((e for e in entries if e["observable"] == observable
                           and e["group"] == group and e["points"] == e["same"]),
                          key=lambda e: -e["speedup_min"] if math.isfinite(e["speedup_min"])
                          else math.inf)
            names = ", ".join(f"{e['name']} (x{_fmt(e['speedup_min'], 2)})" for e in same)
            lines.append(f"- {observable}, {label}: {names or 'none'}")
    return "\n".join(lines)


def brief_markdown(rows: Sequence[dict]) -> str:
    """A few lines for a README: verdicts of the null controls and of the strict arm,
    then, per observable, what is ``same`` at every point and what ``differs`` where."""
    counts = verdict_counts(rows)
    lines = []
    for kind, label in (("control", "Null controls"), ("strict", "Strict stopping rule")):
        if kind in counts:
            c = counts[kind]
            lines.append(f"- {label}: {sum(c.values())} rows, {c['differs']} differs, "
                         f"{c['same']} same, {c['not resolved']} not resolved.")
    entries = cheapest_same(rows)
    for observable in OBSERVABLES:
        chosen = [e for e in entries if e["observable"] == observable]
        same = [e["name"] for e in chosen if e["points"] == e["same"]]
        moved = [f"{e['name']} ({e['differs']} of {e['points']})" for e in chosen
                 if e["differs"]]
        lines.append(f"- {OBSERVABLES[observable]}: same everywhere: "
                     f"{', '.join(same) or 'none'}; differs: {', '.join(moved) or 'none'}.")
    return "\n".join(lines)


def rows_markdown(rows: Sequence[dict]) -> str:
    """Every row of the table as Markdown (difference ± se, verdict, cost)."""
    cells = []
    for r in rows:
        arm = r["setting"] if r["kind"] != "fidelity" else f"{r['setting']} ({r['arm_model']})"
        cells.append([r["model"], int(r["Na"]), f"{r['mu']:g}", arm, r["kind"],
                      r["observable"], f"{int(r['packings'])} ({int(r['kept'])})",
                      _fmt(r["reference_mean"], 4), value_error_text(r["difference"], r["se"]),
                      _fmt(r["detectable"], 2), _fmt(r["p_holm"], 2), _fmt(r["ks_p"], 2),
                      r["verdict"], _fmt(r["cpu_s_median"], 3), _fmt(r["speedup"], 2)])
    return "\n".join(markdown_table(
        ["model", "Na", "mu", "setting", "kind", "observable", "packings (kept)", "reference",
         "difference ± se", "detectable", "p_holm", "KS p", "verdict", "CPU s", "speedup"],
        cells))


def verdict_counts(rows: Sequence[dict]) -> dict:
    """``kind -> {verdict: rows}``."""
    counts: dict = {}
    for row in rows:
        kind = counts.setdefault(row["kind"], dict.fromkeys(statistics.VERDICTS, 0))
        kind[row["verdict"]] += 1
    return counts


def lost_shares(rows: Sequence[dict], default: str = "default") -> list[dict]:
    """Per arm of an ensemble table: ``model``, ``Na``, ``mu`` (of the point; the arm's
    own model and ``Na`` for a simpler model), ``setting``, ``lost`` and ``packings``,
    from its ``lost_fraction`` rows; the default arm of every point once."""
    arms: dict[tuple, dict] = {}
    for row in rows:
        if row["observable"] != "lost_fraction":
            continue
        for setting, model, na, share, count in (
                (default, row["model"], row["Na"], row["reference_mean"],
                 row["reference_packings"]),
                (row["setting"], row["arm_model"], row["arm_Na"], row["mean"],
                 row["packings"])):
            key = (model, int(na), row["mu"], setting)
            arms[key] = {"model": model, "Na": int(na), "mu": row["mu"], "setting": setting,
                         "lost": int(round(share * count)), "packings": int(count)}
    return [arms[key] for key in sorted(arms)]
