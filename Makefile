# One-command set-up: every target creates .venv when it is missing.
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: demo test lint bench docs clean

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PY) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip
	$(BIN)/python -m pip install -q -e ".[dev,docs,io,batch]"
	touch $(STAMP)

demo: $(STAMP)
	$(BIN)/icropt solve examples/letter-a.wkt --half-angle 20 --plot demo.png

test: $(STAMP)
	$(BIN)/ruff check icropt tests benchmarks
	$(BIN)/ruff format --check icropt tests benchmarks
	$(BIN)/python -m pytest -q

lint: $(STAMP)
	$(BIN)/ruff check icropt tests benchmarks
	$(BIN)/ruff format --check icropt tests benchmarks

bench: $(STAMP)
	$(BIN)/python benchmarks/run.py

docs: $(STAMP)
	$(BIN)/python docs/gallery.py
	$(BIN)/mkdocs build --strict

clean:
	rm -rf $(VENV) site .pytest_cache .hypothesis demo.png
