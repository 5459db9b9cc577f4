"""``optimum_penalty``: J at the solver's optimum, beside ``penalty`` (J of the weights returned),
for both solvers, in ``generate --json`` (issue 20)."""

import json
import os
import subprocess
import sys

import pytest

from fontsession import pipeline
from fontsession.store.cache import TemplateCache


@pytest.fixture(scope="module")
def loaded(small_templates):
    folder, cache = small_templates
    with TemplateCache(cache) as c:
        return folder, pipeline.load_templates(folder, c)


def test_the_fast_solvers_posterior_mean_costs_more_than_its_optimum(loaded):
    folder, templates = loaded
    ex = pipeline.parse_spec(f"{folder / 'roboto-latin-400-normal.woff2'}:A")
    gen = pipeline.generate(ex, templates, "fast", chars="AH")
    est = gen.estimate
    assert est.optimum is not None  # one example with adjustments: the posterior mean moved the weights
    assert est.optimum_penalty == est.optimum
    assert est.optimum_penalty <= est.penalty * (1 + 1e-12)


def test_the_paper_solvers_optimum_is_its_penalty(loaded):
    folder, templates = loaded
    ex = pipeline.parse_spec(f"{folder / 'lora-latin-400-normal.woff2'}:A")
    gen = pipeline.generate(ex, templates, "paper", chars="AH", paper_time_limit=2.0)
    assert gen.estimate.optimum is None
    assert gen.estimate.optimum_penalty == gen.estimate.penalty


@pytest.mark.parametrize("solver", ["fast", "paper"])
def test_generate_json_gives_both_penalties(small_templates, tmp_path, solver):
    folder, cache = small_templates
    env = dict(os.environ, FONTSESSION_CACHE=str(cache))
    spec = f"{folder / 'roboto-latin-400-normal.woff2'}:A"
    args = ["generate", "-o", tmp_path / "x.ufo", "-e", spec, "--solver", solver, "--json", "--templates", folder]
    out = subprocess.run(
        [sys.executable, "-m", "fontsession.cli", *map(str, args)], capture_output=True, text=True, env=env, timeout=600
    )
    assert out.returncode == 0, out.stderr
    rep = json.loads(out.stdout)
    assert isinstance(rep["optimum_penalty"], float) and isinstance(rep["penalty"], float)
    if solver == "paper":
        assert rep["optimum_penalty"] == rep["penalty"]
    else:
        assert rep["optimum_penalty"] <= rep["penalty"] * (1 + 1e-12)
