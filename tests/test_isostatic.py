"""Isostaticity at jamming onset after rattler removal (docs/model.md#isostaticity; the
paper's central claim).

- Frictionless disks: exactly ``Npp = 2N' - 1`` (iterated 3-contact rattler rule).
- GA disks: ``Ncaa = 3N' - 1`` within 2% for every ``mu_eff`` (iterated 3-asperity-contact
  rule); the paper: "Deviations from isostaticity are less than 2% for all N and Na".

Each packing costs a few seconds; the whole module stays well under two minutes.
"""

import functools

import numpy as np
import pytest

from fricjam import protocol
from fricjam.analysis import ContactSummary

pytestmark = pytest.mark.slow

NA = 16


@functools.lru_cache(maxsize=None)
def packing(model, n, mu, seed):
    return protocol.quench(model, n, mu, NA, np.random.default_rng(seed))


def describe(p, s, seed):
    return (f"seed={seed} status={p.status} E/N={p.energy / s.n_particles:.4g} "
            f"phi={p.phi:.5f} N'={s.n_nonrattlers} Nr={s.n_rattlers} Npp={s.n_pp} "
            f"Ncaa={s.n_caa} isostatic={s.n_isostatic} nu={s.nu:.4f}")


@pytest.mark.parametrize("n", [12, 24])
def test_frictionless_packings_are_exactly_isostatic(n):
    seeds = range(6)
    ok = 0
    for seed in seeds:
        p = packing("frictionless", n, 1.0, seed)
        if p.status != "ok":
            continue
        ok += 1
        s = ContactSummary().compute("frictionless", p)
        assert s.n_nonrattlers > 0, describe(p, s, seed)
        assert s.n_pp == 2 * s.n_nonrattlers - 1, describe(p, s, seed)
        assert s.nu == pytest.approx(1.0)
    assert ok >= len(seeds) - 1, f"only {ok} of {len(seeds)} frictionless packings are ok"


@pytest.mark.parametrize("mu_eff", [0.01, 0.1, 1.0])
@pytest.mark.parametrize("seed", [0, 1, 2, 3, 4])
def test_ga_packings_are_isostatic_in_asperity_contacts(mu_eff, seed):
    n = 12
    p = packing("ga", n, mu_eff, seed)
    s = ContactSummary().compute("ga", p)
    info = f"mu_eff={mu_eff} " + describe(p, s, seed)
    assert p.status == "ok", info
    assert s.n_nonrattlers > 0, info
    target = 3 * s.n_nonrattlers - 1
    assert abs(s.n_caa - target) <= 0.02 * target, info
    assert abs(s.nu - 1.0) <= 0.02, info
