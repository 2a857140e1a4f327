"""The generated documentation matches its sources: the results pages and the README's results block
re-render from ``docs/results/data`` to the committed files, and the env page from the ``SlipHopperEnv``
docstring. Each check also fails on a hand-edited copy (shown on a copy of the tree, not the tree)."""

from __future__ import annotations

import importlib.util
import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
SCRIPTS = ROOT / "docs" / "scripts"


def _load(name: str):
    spec = importlib.util.spec_from_file_location(name, SCRIPTS / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


render_results = _load("render_results")
gen_env_page = _load("gen_env_page")


def _copy_of_the_tree(tmp_path: Path) -> Path:
    root = tmp_path / "tree"
    shutil.copytree(ROOT / "docs" / "results", root / "docs" / "results")
    shutil.copy(ROOT / "README.md", root / "README.md")
    return root


def test_the_committed_results_pages_and_readme_block_are_what_the_data_renders():
    assert render_results.differing(ROOT) == []


def test_a_hand_edited_results_page_is_caught(tmp_path):
    root = _copy_of_the_tree(tmp_path)
    assert render_results.differing(root) == []
    page = root / "docs" / "results" / "tracking.md"
    cell = render_results.load(root / "docs" / "results" / "data")["tracking"]["tables"]["paper"]["rows"][0][1]
    assert cell in page.read_text(encoding="utf-8")
    page.write_text(page.read_text(encoding="utf-8").replace(cell, "9" + cell, 1), encoding="utf-8")
    assert render_results.differing(root) == [page]


def test_a_hand_edited_readme_block_is_caught(tmp_path):
    root = _copy_of_the_tree(tmp_path)
    readme = root / "README.md"
    text = readme.read_text(encoding="utf-8")
    headline = render_results.load(root / "docs" / "results" / "data")["performance"]["headline"]
    assert headline in text
    readme.write_text(text.replace(headline, headline.replace("hops/s", "hops per second", 1)), encoding="utf-8")
    assert render_results.differing(root) == [readme]


def test_the_readme_loads_block_is_the_page_s_table_and_verdicts(tmp_path):
    """The README's loads block holds the loads page's ultra table and verdicts; a hand edit there is caught."""
    root = _copy_of_the_tree(tmp_path)
    data = render_results.load(root / "docs" / "results" / "data")["loads"]
    readme = root / "README.md"
    text = readme.read_text(encoding="utf-8")
    begin, end = render_results.block_markers("loads")
    block = text.split(begin, 1)[1].split(end, 1)[0]
    assert render_results.markdown_table(data["tables"]["ultra"]) in block
    assert all(verdict in block for verdict in data["verdicts"])
    tmm_row = "| " + " | ".join(data["tables"]["ultra"]["rows"][0]) + " |"
    peak_cell = data["tables"]["ultra"]["rows"][0][1]  # TMM's median peak GRF, a cell the page holds
    readme.write_text(text.replace(tmm_row, tmm_row.replace(peak_cell, peak_cell + "9")), encoding="utf-8")
    assert render_results.differing(root) == [readme]


def test_the_readme_rl_block_holds_the_ratio_oracle_and_headroom_tables_in_order():
    data = render_results.load(ROOT / "docs" / "results" / "data")["rl_benchmark"]
    begin, end = render_results.block_markers("rl_benchmark")
    block = (ROOT / "README.md").read_text(encoding="utf-8").split(begin, 1)[1].split(end, 1)[0]
    tables = [render_results.markdown_table(data["tables"][key]) for key in ("report", "oracle", "headroom")]
    positions = [block.index(table) for table in tables]
    assert positions == sorted(positions)
    assert "| ppo-residual (shipped) |" in block and "| around-tmm |" in block


def test_every_results_page_has_one_provenance_stamp():
    for page in sorted((ROOT / "docs" / "results").glob("*.md")):
        if page.name == "index.md":
            continue
        assert page.read_text(encoding="utf-8").count("*Provenance: commit") == 1, page.name


def test_the_committed_env_page_is_the_docstring_s(tmp_path):
    assert (ROOT / "docs" / "env.md").read_text(encoding="utf-8") == gen_env_page.render()
    edited = tmp_path / "env.md"
    edited.write_text(gen_env_page.render().replace("## Rewards", "## Reward"), encoding="utf-8")
    assert gen_env_page.main(["--check", "--out", str(edited)]) == 1
    assert gen_env_page.main(["--check"]) == 0


def test_a_job_s_tables_enter_the_data_with_a_fresh_provenance_stamp(tmp_path):
    """The import path: each sourced table of a page takes the rows of the job's table that has its columns
    (cut to them, in the page's order), the provenance is stamped, and the re-rendered page shows the new
    figure; an unsourced table is left as it is."""
    root = _copy_of_the_tree(tmp_path)
    data = render_results.load(root / "docs" / "results" / "data")["tracking"]
    job = tmp_path / "job"
    expected = {}
    for profile in ("paper", "ultra", "braking"):
        # A profile's two tables (tracking, landings) are cut from the one report table, the policy in both.
        tracking, landings = data["tables"][profile], data["tables"][f"{profile}_landings"]
        for table in (tracking, landings):
            assert table["source"] == {"file": f"evaluation-{profile}/report.md"}
        whole = tracking["columns"] + landings["columns"][1:]
        # The job's table has one more column, in front, and its columns in another order.
        columns = ["extra"] + whole[::-1]
        rows = [[f"x{i}"] + (list(a) + list(b)[1:])[::-1]
                for i, (a, b) in enumerate(zip(tracking["rows"], landings["rows"], strict=True))]
        rows[0][columns.index("speed RMSE (m/s)")] = f"0.{len(profile)}99 ± 0.001"
        for key, table in ((profile, tracking), (f"{profile}_landings", landings)):
            expected[key] = [[row[columns.index(column)] for column in table["columns"]] for row in rows]
        (job / f"evaluation-{profile}").mkdir(parents=True)
        (job / f"evaluation-{profile}" / "report.md").write_text(
            "# Evaluation\n\nSome text.\n\n" + render_results.markdown_table({"columns": columns, "rows": rows})
            + "\n\nMore text.\n", encoding="utf-8")
    imported_keys = render_results.import_job("tracking", job, "slip-bench run", "35 s", root=root, commit="abc1234")
    assert imported_keys == ["paper", "paper_landings", "ultra", "ultra_landings", "braking", "braking_landings"]
    imported = render_results.load(root / "docs" / "results" / "data")["tracking"]
    for key, rows in expected.items():
        assert imported["tables"][key]["rows"] == rows
    assert imported["provenance"]["commit"] == "abc1234" and imported["provenance"]["wall_time"] == "35 s"
    page = root / "docs" / "results" / "tracking.md"
    assert render_results.differing(root) == [page]  # the headline (the README row) did not change
    page.write_text(render_results.render_all(root)[page], encoding="utf-8")
    text = page.read_text(encoding="utf-8")
    assert "| tmm | 0.599 ± 0.001 |" in text and "`abc1234`" in text


def test_a_table_without_a_source_is_left_as_it_is(tmp_path):
    root = _copy_of_the_tree(tmp_path)
    path = root / "docs" / "results" / "data" / "robustness.json"
    data = json.loads(path.read_text(encoding="utf-8"))
    data["tables"]["kept"] = {"columns": ["policy", "3 m/s"], "rows": [["tmm", "15 / 15"]]}
    path.write_text(json.dumps(data), encoding="utf-8")
    before = render_results.load(root / "docs" / "results" / "data")["robustness"]["tables"]
    summary = tmp_path / "job" / "summary.md"
    summary.parent.mkdir()
    summary.write_text("\n\n".join(render_results.markdown_table(before[key]) for key in ("fall_rate", "largest_curb")),
                       encoding="utf-8")
    assert render_results.import_job("robustness", summary.parent, "x", "1 s", root=root, commit="abc1234") == [
        "fall_rate", "largest_curb"]
    after = render_results.load(root / "docs" / "results" / "data")["robustness"]["tables"]
    assert after == before


def test_a_job_without_the_page_s_columns_is_refused_and_nothing_is_written(tmp_path):
    root = _copy_of_the_tree(tmp_path)
    path = root / "docs" / "results" / "data" / "tracking.json"
    before = path.read_text(encoding="utf-8")
    job = tmp_path / "job"
    for profile in ("paper", "ultra"):  # braking's report is missing
        (job / f"evaluation-{profile}").mkdir(parents=True)
        (job / f"evaluation-{profile}" / "report.md").write_text("| policy | b |\n|---|---|\n| 1 | 2 |\n",
                                                               encoding="utf-8")
    with pytest.raises(SystemExit, match="no table with the columns"):
        render_results.import_job("tracking", job, "x", "1 s", root=root, commit="abc1234")
    assert path.read_text(encoding="utf-8") == before


def test_a_joined_table_pairs_two_tables_row_by_row_and_copies_neither():
    """A before -> after table: each cell is the first table's and the second's, matched by the key column;
    a key the second table lacks has no row, and a column missing from either table is an error."""
    tables = {
        "before": {"columns": ["policy", "3 m/s"], "rows": [["tmm", "6 / 9"], ["hmm", "3 / 12"], ["old", "1 / 1"]]},
        "after": {"columns": ["policy", "3 m/s", "6 m/s"], "rows": [["hmm", "15 / 15", "x"], ["tmm", "15 / 12", "y"]]},
        "change": {"columns": ["policy", "3 m/s"],
                   "joined": {"tables": ["before", "after"], "by": "policy", "with": " -> "}},
        "broken": {"columns": ["policy", "6 m/s"],
                   "joined": {"tables": ["before", "after"], "by": "policy", "with": " -> "}},
    }
    rows = render_results.resolve(tables, "change")["rows"]
    assert rows == [["tmm", "6 / 9 -> 15 / 12"], ["hmm", "3 / 12 -> 15 / 15"]]
    with pytest.raises(ValueError, match="6 m/s"):
        render_results.resolve(tables, "broken")


def test_the_readme_blind_running_block_sets_the_sighted_reference_beside_the_blind_policies():
    data = render_results.load(ROOT / "docs" / "results" / "data")["blind_running"]
    begin, end = render_results.block_markers("blind_running")
    block = (ROOT / "README.md").read_text(encoding="utf-8").split(begin, 1)[1].split(end, 1)[0]
    rows = data["tables"]["bumps"]["rows"]
    for speed in ("13", "15"):
        policies = {row[1] for row in rows if row[0] == speed}
        assert {"tmm", "hmm", "numerical", "table", "tmm-sighted"} <= policies
    for row in rows:
        assert "| " + " | ".join(row) + " |" in block


MAX_TABLE_COLUMNS = 9


def _wide_tables(root: Path) -> list[tuple[str, int, list[str]]]:
    """``(file, column count, header)`` of every Markdown table of the results pages and the README wider than
    :data:`MAX_TABLE_COLUMNS`."""
    files = sorted((root / "docs" / "results").glob("*.md")) + [root / "README.md"]
    return [(str(path.relative_to(root)), len(table["columns"]), table["columns"])
            for path in files for table in render_results.markdown_tables(path.read_text(encoding="utf-8"))
            if len(table["columns"]) > MAX_TABLE_COLUMNS]


def test_no_results_table_is_wider_than_nine_columns():
    """A wider table does not fit the page: it is split into groups of columns, its first column repeated."""
    assert _wide_tables(ROOT) == []


def test_a_ten_column_table_is_caught(tmp_path):
    root = _copy_of_the_tree(tmp_path)
    page = root / "docs" / "results" / "tracking.md"
    columns = [f"c{i}" for i in range(MAX_TABLE_COLUMNS + 1)]
    wide = render_results.markdown_table({"columns": columns, "rows": [columns]})
    page.write_text(page.read_text(encoding="utf-8") + "\n" + wide + "\n", encoding="utf-8")
    assert _wide_tables(root) == [("docs/results/tracking.md", MAX_TABLE_COLUMNS + 1, columns)]


def test_the_env_page_s_arguments_table_has_every_config_key_with_its_unit_and_range():
    import dataclasses

    from slip_env.config import CONTROLLER_BOUNDS, ENV_BOUNDS, HOPPER_BOUNDS, ControllerConfig, EnvConfig, HopperConfig
    from slip_env.disturbances import DISTURBANCE_BOUNDS, DisturbanceConfig

    page = (ROOT / "docs" / "env.md").read_text(encoding="utf-8")
    rows = {line.split("|")[1].strip(" `"): line for line in page.splitlines() if line.startswith("| `")}
    for cls, bounds in ((HopperConfig, HOPPER_BOUNDS), (ControllerConfig, CONTROLLER_BOUNDS), (EnvConfig, ENV_BOUNDS),
                        (DisturbanceConfig, DISTURBANCE_BOUNDS)):
        for field in dataclasses.fields(cls):
            assert field.name in rows, field.name
            if field.name in bounds:
                assert ("(" if bounds[field.name][2] else "[") in rows[field.name], field.name
    assert "| kg |" in rows["mass_kg"] and "| N/m |" in rows["stiffness_max_n_per_m"] and "| s |" in rows["timestep_s"]


def _first_python_block(text: str) -> str:
    return re.search(r"```python\n(.*?)```", text, re.S).group(1)


@pytest.mark.slow
def test_the_landing_page_example_is_the_readme_s_and_prints_what_it_says() -> None:
    """The 15-line example of the landing page and of the README is one text, and it prints the line both say."""
    landing = (ROOT / "docs" / "index.md").read_text(encoding="utf-8")
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    code = _first_python_block(landing)
    assert code == _first_python_block(readme)
    said = re.search(r"prints `([^`]+)`", landing).group(1)
    assert f"prints `{said}`" in readme
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, timeout=600,
                         env={**os.environ, "MUJOCO_GL": "egl"})
    assert run.returncode == 0, run.stderr
    assert run.stdout.strip().splitlines()[-1] == said


def _rl_report(job: Path, tables: dict, seed: int) -> dict:
    """A benchmark report folder: ``report.md`` with the page's tables, ``rl_benchmark.json`` with seeded curves."""
    rng = np.random.default_rng(seed)
    hops = [2048 * (i + 1) for i in range(4)]
    learners = {}
    for name in ("ppo-residual", "ppo-scratch"):
        iqm = rng.uniform(0.05, 0.5, len(hops))
        learners[name] = {"runs": 5, "seeds": [1000, 1001, 1002, 1003, 1004],
                          "learning_curve": {"timesteps": hops, "iqm": iqm.tolist(), "ci_low": (0.8 * iqm).tolist(),
                                             "ci_high": (1.3 * iqm).tolist()}}
    summary = {"learners": learners, "tmm": {"validation_speed_rmse_m_per_s": 0.2, "test_speed_rmse_m_per_s": {}}}
    job.mkdir(parents=True)
    (job / "report.md").write_text("\n\n".join(render_results.markdown_table(t) for t in tables.values()),
                                   encoding="utf-8")
    (job / "rl_benchmark.json").write_text(json.dumps(summary), encoding="utf-8")
    return summary


def test_the_rl_page_s_learning_curves_enter_with_the_report_and_are_drawn_by_the_benchmark_s_function(tmp_path):
    from evaluation.rl_benchmark.plots import learning_curve_data, plot_learning_curves

    root = _copy_of_the_tree(tmp_path)
    results = root / "docs" / "results"
    figure = render_results.FIGURES["rl_benchmark"]["learning_curves"]
    tables = render_results.load(results / "data")["rl_benchmark"]["tables"]
    summary = _rl_report(tmp_path / "job", tables, seed=11)
    render_results.import_job("rl_benchmark", tmp_path / "job", "slip-bench rl-benchmark", "1 s", root=root,
                              commit="abc1234")
    data = render_results.load(results / "data")["rl_benchmark"]
    assert data["figures"]["learning_curves"] == learning_curve_data(summary)
    assert data["tables"] == tables
    plot_learning_curves(summary, tmp_path / "benchmark.png")  # what the benchmark writes into its report
    assert (results / figure.png).read_bytes() == (tmp_path / "benchmark.png").read_bytes()
    page = results / "rl_benchmark.md"
    text = render_results.render_all(root)[page]
    assert f"![{figure.alt}]({figure.png})" in text and "`slip-bench rl-benchmark`" in figure.caption
    assert text.count(figure.caption) == 1


def test_an_rl_report_without_its_json_is_refused_and_nothing_is_written(tmp_path):
    root = _copy_of_the_tree(tmp_path)
    results = root / "docs" / "results"
    path = results / "data" / "rl_benchmark.json"
    png = results / render_results.FIGURES["rl_benchmark"]["learning_curves"].png
    before, png_before = path.read_text(encoding="utf-8"), png.read_bytes()  # the committed figure
    _rl_report(tmp_path / "job", json.loads(before)["tables"], seed=12)
    (tmp_path / "job" / "rl_benchmark.json").unlink()
    with pytest.raises(SystemExit, match="rl_benchmark.json: no such file"):
        render_results.import_job("rl_benchmark", tmp_path / "job", "x", "1 s", root=root, commit="abc1234")
    assert path.read_text(encoding="utf-8") == before and png.read_bytes() == png_before
