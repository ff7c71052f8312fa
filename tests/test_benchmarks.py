"""The benchmark scripts of benchmarks/ start (their imports hold and their options parse) and
describe their options; running them for real takes minutes and is not part of the tests."""

from __future__ import annotations

import pytest

from conftest import REPO, script_help

BENCHMARKS = REPO / "benchmarks"
# script -> an option its --help must describe
OPTIONS = {
    "bench_batch.py": "--sizes",
    "bench_extract.py": "--sizes",
    "bench_stages.py": "--sizes",
    "robustness.py": "--truth-degrees",
}


def test_every_benchmark_is_listed():
    assert sorted(p.name for p in BENCHMARKS.glob("*.py")) == sorted(OPTIONS)


@pytest.mark.parametrize("script", sorted(OPTIONS))
def test_benchmark_script_starts(script):
    assert OPTIONS[script] in script_help(BENCHMARKS / script)
