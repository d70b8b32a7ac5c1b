"""Checks the lab notebook and runs it top to bottom against a server.

    python run_notebook.py --check-clean NOTEBOOK...   # no outputs, no execution counts
    python run_notebook.py NOTEBOOK [--cwd FOLDER]     # execute it (nbclient, ipykernel)

The check needs nothing beyond Python. Executing needs nbclient and ipykernel (and what
the notebook imports: the quartercar client and matplotlib) in this Python; the kernel is
this environment's ``python3`` (its kernel spec wins over a user's of that name). The
server and token come from QUARTERCAR_URL and QUARTERCAR_TOKEN, as in the notebook. After
the notebook's own cells one more is run that checks the values the notebook computed for
the repository's sample Tracker export (so run it on that file, the default). Files the
notebook writes land in --cwd (default: the notebook's folder). Exits non-zero when a
notebook is not clean or a cell fails.
"""

import argparse
import json
import os
import sys
from pathlib import Path

# What the notebook must have found for the shipped sample and the Table 1 bench.
SAMPLE_CHECKS = r'''
assert abs(modal["body"]["f_undamped_hz"] - 1.7617) < 0.001, modal["body"]
assert TRACKER_FILE.name == "sample_tracker_tab.txt", TRACKER_FILE
assert diag["rows_kept"] == 181, diag["rows_kept"]
assert 1.65 < free["natural_frequency_hz"] < 1.75, free["natural_frequency_hz"]
assert 0.17 < free["damping_ratio"] < 0.23, free["damping_ratio"]
assert abs(other["differences"]["frequency_hz"]["rel"]) < 0.10, other["differences"]
assert other["metrics"]["r2"] > 0.95, other["metrics"]
assert Path("compare.svg").read_text(encoding="utf-8").startswith("<svg")
assert study["status"] == "succeeded" and fit["converged"], study["status"]
assert fit["rms_after_m"] < 0.002 < fit["rms_before_m"], (fit["rms_before_m"], fit["rms_after_m"])
assert 175 < fit["estimates"]["k_s"]["value"] < 195, fit["estimates"]
assert 6 < fit["estimates"]["c_s"]["value"] < 8, fit["estimates"]
assert refit["metrics"]["rmse"] < other["metrics"]["rmse"], (refit["metrics"], other["metrics"])
assert sweep["status"] == "succeeded" and len(rows) == 9, len(rows)
bench_row = [r for r in rows if r["k_s"] == 200 and r["c_s"] == 8][0]
assert abs(bench_row["body_f_hz"] - 1.7652) < 0.005, bench_row
print("sample checks passed")
'''


def unclean(path: Path) -> list:
    """What keeps a notebook from being clean: outputs or execution counts of code cells."""
    nb = json.loads(path.read_text(encoding="utf-8"))
    problems = []
    for number, cell in enumerate(nb["cells"], start=1):
        if cell["cell_type"] != "code":
            continue
        if cell.get("outputs"):
            problems.append(f"cell {number} has outputs")
        if cell.get("execution_count") is not None:
            problems.append(f"cell {number} has an execution count")
    return problems


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("notebooks", nargs="+", type=Path)
    parser.add_argument("--check-clean", action="store_true", help="only check that outputs are stripped")
    parser.add_argument("--cwd", type=Path, help="working folder of the kernel (default: the notebook's)")
    parser.add_argument("--timeout", type=int, default=300, help="seconds a cell may take")
    args = parser.parse_args()

    if args.check_clean:
        failed = 0
        for path in args.notebooks:
            problems = unclean(path)
            for problem in problems:
                print(f"{path}: {problem}", file=sys.stderr)
            failed += bool(problems)
            if not problems:
                print(f"{path}: clean")
        if failed:
            print("strip them with: jupyter nbconvert --clear-output --inplace NOTEBOOK", file=sys.stderr)
        return 1 if failed else 0

    # This environment's kernel spec (installed with ipykernel) before a user's own.
    os.environ["JUPYTER_PREFER_ENV_PATH"] = "1"
    import nbformat
    from nbclient import NotebookClient

    for path in args.notebooks:
        nb = nbformat.read(path, as_version=4)
        nb.cells.append(nbformat.v4.new_code_cell(SAMPLE_CHECKS.strip()))
        cwd = (args.cwd or path.resolve().parent).resolve()
        client = NotebookClient(nb, timeout=args.timeout, kernel_name="python3",
                                resources={"metadata": {"path": str(cwd)}})
        client.execute()  # raises CellExecutionError, with the cell and its traceback
        for cell in nb.cells:
            for output in cell.get("outputs", []):
                if output.get("output_type") == "stream" and output.get("name") == "stdout":
                    sys.stdout.write(output["text"])
        print(f"{path}: {sum(c.cell_type == 'code' for c in nb.cells)} code cells ran")
    return 0


if __name__ == "__main__":
    sys.exit(main())
