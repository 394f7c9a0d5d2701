# Two commands: `make demo` meshes a bundled example into out/; `make test` runs the test suite.
# Each creates the virtual environment .venv on first use.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin

.PHONY: demo test bench clean

$(BIN)/.installed: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e ".[test]"
	touch $@

demo: $(BIN)/.installed
	$(BIN)/autoquad mesh data/nonconvex-9gon.geojson --kind quad9 --divisions 4 \
		-o out/nonconvex-9gon.npz --plot out/nonconvex-9gon.png --report out/nonconvex-9gon.html
	@echo "wrote out/nonconvex-9gon.npz, out/nonconvex-9gon.png, out/nonconvex-9gon.html"

test: $(BIN)/.installed
	$(BIN)/python -m pytest -q

bench: $(BIN)/.installed
	$(BIN)/python benchmarks/pipeline.py

clean:
	rm -rf $(VENV) out .pytest_cache
