# Set-up and the two entry points of the README: `make demo` and `make test`.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
## numba's compiled u3d kernels survive here (u3d/cache.py: one folder per version of the u3d sources).
export NUMBA_CACHE_DIR ?= $(HOME)/.cache/heritage-publisher/numba

.PHONY: demo test check lint setup system-deps verapdf benchmarks clean

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip

$(STAMP): $(BIN)/python pyproject.toml
	$(BIN)/python -m pip install --quiet -e '.[test]'
	touch $(STAMP)

## The viewer bundle (three.js + the viewer's ES modules, one classic script, by esbuild; the
## normals' WebAssembly, the boot script and the CSS; all gitignored).
BUNDLE := templates/html/dist/viewer.js
$(BUNDLE): package.json package-lock.json templates/html/build.mjs templates/html/boot.js \
          templates/html/viewer.css $(wildcard templates/html/src/*.js templates/html/src/*.wat)
	npm ci --no-audit --no-fund --loglevel=error
	npm run --silent build

setup: $(STAMP) $(BUNDLE)
	$(BIN)/python -m u3d warm --quiet

## The demo: set up, then build the bundled sample column into demo-out/.
demo: setup
	$(BIN)/publisher demo -o demo-out

## System packages the tests drive for real (TeX with media9, Chromium, qpdf, poppler).
system-deps:
	./.ci/system-deps

## The PDF/A validator the tests run: veraPDF's library behind a small command line (tools/verapdf,
## JDK 17 and Maven; the dependencies come from Maven Central into ~/.m2 on the first build).
VERAPDF := tools/verapdf/target/verapdf-runner.jar
$(VERAPDF): tools/verapdf/pom.xml $(wildcard tools/verapdf/src/main/java/org/heritagepublisher/verapdf/*.java)
	mvn -B -q -f tools/verapdf/pom.xml package

verapdf: $(VERAPDF)

## The tests: set up everything they need, then the linter and every test (the README's and CI's command).
test: system-deps setup verapdf lint
	$(BIN)/python -m pytest -q --durations=30

## For developers, between commits: the linter and the tests not marked slow (no whole build, no
## subprocess), in a few minutes.
check: setup lint
	$(BIN)/python -m pytest -q -m "not slow"

lint: setup
	$(BIN)/ruff check .

benchmarks: setup
	$(BIN)/python benchmarks/pipeline.py

clean:
	rm -rf $(VENV) demo-out build dist *.egg-info
