"""The catalogue of claims (``fricjam.stages.claims.catalogue``): its rows are well formed,
docs/model.md shows it as it is, malformed rows are refused naming the claim, and the
further Q_opt readings are counted apart from the claims."""

import pathlib
import shutil

import pytest

from fricjam.io import replace_block
from fricjam.stages import claims
from fricjam.stages.claims import catalogue, measures

DOCS = pathlib.Path(__file__).parents[1] / "docs" / "model.md"
PACKAGE = pathlib.Path(catalogue.__file__).parent


def test_docs_model_shows_the_catalogue(tmp_path):
    """docs/model.md#headline-claims is what ``fricjam claims --catalogue --into`` writes."""
    copy = tmp_path / "model.md"
    shutil.copy(DOCS, copy)
    replace_block(copy, "claims", claims.catalogue_markdown())
    assert copy.read_text() == DOCS.read_text(), (
        "docs/model.md is stale: run fricjam claims --catalogue --into docs/model.md")


def test_every_row_is_well_formed():
    entries = claims.entries()
    assert len({e.claim for e in entries}) == len(entries)
    for e in entries:
        text = catalogue.statement_of(e)  # every template field is known
        assert "{" not in text and "}" not in text, e.claim
        if "model" in e.arguments:
            assert str(e.arguments["model"]).upper() in text, e.claim
        assert isinstance(catalogue.target_of(e), float)
    used = {e.measure for e in entries}
    assert used == set(measures.MEASURES), "a measure no claim uses"
    assert {e.paper for e in entries} == set(catalogue.paper_words().values())


def test_the_q_opt_readings_are_one_claim_each_read_fourteen_ways():
    from fricjam.analysis.modes import Q_READINGS

    readings = claims.reading_ids()
    ways = len(Q_READINGS) * len(catalogue.READING_WEIGHTS)
    assert len(readings) == 2 * (ways - 1)
    primary = [e.claim for e in claims.entries() if e.fields and e.primary]
    assert primary == ["q_opt_low_frequency", "q_opt_high_frequency"]
    assert "q_opt_rweighted_low_frequency" in readings


def test_summary_counts_claims_and_readings_apart():
    rows = [{"claim": "q_opt_low_frequency", "verdict": "agrees"},
            {"claim": "q_opt_theta_low_frequency", "verdict": "disagrees"},
            {"claim": "phi_low_friction_ga", "verdict": "not resolved"}]
    assert claims.summary(rows) == ("2 claims: 1 agrees, 0 disagrees, 1 not resolved; "
                                    "1 further Q_opt readings: 0 agrees, 1 disagrees, "
                                    "0 not resolved")
    assert "readings" not in claims.summary(rows[2:])


def test_named_numbers_and_study_targets():
    entry = {e.claim: e for e in claims.entries()}
    assert entry["phi_low_friction_ga"].arguments["mu"] == measures.LOW_MU
    assert catalogue.target_of(entry["crossover_phi_ga"]) == measures.LOG_MU_STAR
    assert catalogue.target_of(entry["fig1_isostatic_ga"]) == 17.0  # the paper's N = 6


def _edited(tmp_path, old: str, new: str) -> pathlib.Path:
    """A copy of the package's catalogue with one text replaced."""
    shutil.copy(PACKAGE / "paper.tsv", tmp_path / "paper.tsv")
    text = (PACKAGE / "catalogue.tsv").read_text()
    assert old in text
    (tmp_path / "catalogue.tsv").write_text(text.replace(old, new, 1))
    return tmp_path


@pytest.mark.parametrize("old, new, message", [
    ("\tvalue\t0.84", "\tabout\t0.84", "phi_low_friction_ga: kind 'about'"),
    ("\tat\tmodel=ga name=phi mu=low", "\tpoint\tmodel=ga name=phi mu=low",
     "phi_low_friction_ga: unknown measure 'point'"),
    ("phi_low_friction_ga\trange", "phi_low_friction_ga\tranges",
     "phi_low_friction_ga: no paper.tsv key 'ranges'"),
    ("model=ga name=phi mu=low", "model=ga name=phi mu", "argument 'mu' is not KEY=VALUE"),
    ("phi_high_friction_ga\t", "phi_low_friction_ga\t", "claim ids used twice"),
    ("0.5\t\tyes\t\tat", "0.5\t\tyes\t\tsmallest", "a limit claim measures one of"),
    ("\tyes\t\tat\tmodel=ga name=phi mu=low", "\ttrue\t\tat\tmodel=ga name=phi mu=low",
     "limit is 'yes' or empty"),
    ("0.25 * xi_peak_low_friction_ga", "quarter", "resolution 'quarter' is not"),
    ("\tvalue\t0.84\t0.005", "\tvalue\tmuch\t0.005", "target 'much' is not a number"),
    ("\tvalue\t0.84\t0.005", "\tvalue\t0.84\tsome", "tolerance 'some' is not a number"),
    ("\tq_readings\t", "\tq_reads\t", "unknown over 'q_reads'"),
    ("model=ga name=phi mu=low", "model=ga name=phi mu=lo", "mu=lo is not a number or one of"),
    ("model=ga name=phi mu=low", "model=ga phi=name mu=low",
     "arguments of at: missing a required argument: 'name'"),
    ("0.25 * xi_peak_low_friction_ga", "0.25 * xi_peak_high_friction_ga",
     "is not 'FACTOR \\* CLAIM' of an earlier claim"),
])
def test_malformed_rows_are_refused_naming_the_claim(tmp_path, old, new, message):
    directory = _edited(tmp_path, old, new)
    with pytest.raises(ValueError, match="catalogue.tsv: .*" + message.replace("(", r"\(")):
        catalogue.entries(directory)
