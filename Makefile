# Two commands do all the set-up on a fresh machine:
#   make report   writes the reports of every shipped scenario into reports/
#   make test     runs the whole test suite
# Both create .venv and install roadload into it; system packages (WeasyPrint's
# Pango, LibreOffice for the workbook checks) come from .ci/system-deps.

PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed-stamp

.PHONY: report test lint bench clean system-deps-report system-deps-test

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip
	$(BIN)/python -m pip install -q -e '.[test]'
	touch $(STAMP)

system-deps-report:
	./.ci/system-deps report

system-deps-test:
	./.ci/system-deps test

report: $(STAMP) system-deps-report
	$(BIN)/report scenarios/

test: $(STAMP) system-deps-test
	$(BIN)/python -m pytest

lint: $(STAMP)
	$(BIN)/ruff check src tests benchmarks
	$(BIN)/ruff format --check src tests benchmarks

bench: $(STAMP) system-deps-report
	$(BIN)/python benchmarks/bench_engine.py
	$(BIN)/python benchmarks/bench_workbook.py
	$(BIN)/python benchmarks/bench_pdf.py

clean:
	rm -rf $(VENV) reports/*/ reports/.*.partial-* build dist
