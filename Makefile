# One-command set-up: every target creates .venv and installs the pinned dependencies first.
PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin
PY     := $(BIN)/python
STAMP  := $(VENV)/.installed
JB_FLAGS ?=
# everything a make command starts carries this mark, so that the stray check counts only its own processes
ifndef DELTACOURSE_BUILD_ID
DELTACOURSE_BUILD_ID := $(shell date +%s%N)
endif
export DELTACOURSE_BUILD_ID

.PHONY: help install vendor no-strays book book-strict book-student student-notebooks assignments grade browser-test test unit notebooks lint lab clean lock benchmarks

help:
	@echo "make book    build the HTML book (every notebook executed) into _build/html"
	@echo "make test    unit tests, doctests and every notebook through nbval, cell by cell (tools/nbval_book.py)"
	@echo "make lint    ruff: lint and format check of the Python sources (config in pyproject.toml)"
	@echo "make lab     JupyterLab on the notebooks"
	@echo "make book-student / make student-notebooks   the students' edition, without solutions"
	@echo "make assignments   graded assignments, one per chapter: an nbgrader course in _build/assignments"
	@echo "make grade ASSIGNMENT=chN [JOBS=N]   autograde and verify the submissions of an assignment there"
	@echo "make browser-test   the built book in headless Chromium, offline"
	@echo "make vendor  refresh the book's committed JavaScript from its pinned npm packages (needs npm)"
	@echo "make clean   remove the build and the virtual environment"

$(STAMP): pyproject.toml constraints.txt
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --disable-pip-version-check -c constraints.txt -e ".[book,test,lab,grading]"
	$(PY) tools/kernelspec.py >/dev/null
	touch $(STAMP)

# the JavaScript the built book serves itself (MathJax, RequireJS, the widgets' HTML manager) is committed in
# book/_vendor/assets; a maintainer refreshes it (needs npm) from the packages pinned in book/_vendor/package.json
NPM_STAMP := book/_vendor/node_modules/.installed
$(NPM_STAMP): book/_vendor/package.json book/_vendor/package-lock.json
	cd book/_vendor && npm ci --no-audit --no-fund --ignore-scripts --loglevel=error
	touch $(NPM_STAMP)

vendor: $(STAMP) $(NPM_STAMP)
	$(PY) tools/vendor.py

install: $(STAMP)

# while the book is built, interactive studies precompute their panes (deltacourse/explorer.py)
STATIC := DELTACOURSE_STATIC_WIDGETS=1

# jupyter-book with Sphinx reading in parallel: the notebooks execute two at a time on two cores (tools/jb.py)
JB := $(PY) tools/jb.py

# a page is rebuilt when its notebook changed, or (tools/stale.py) when a package module it uses did
book: $(STAMP)
	@$(PY) tools/stale.py
	$(STATIC) $(JB) build . $(JB_FLAGS)
	@$(MAKE) --no-print-directory no-strays

# the build with warnings as errors, as CI runs it
book-strict: $(STAMP)
	@$(PY) tools/stale.py
	$(STATIC) $(JB) build . -W -n --keep-going
	@$(MAKE) --no-print-directory no-strays

# both cores: unit tests spread over two workers, notebooks two at a time (each one whole in one worker)
XDIST := -n 2 --dist loadfile

# one pytest run for the unit tests, the doctests and the notebooks, so that neither core idles between them
# (the notebooks, the longest files, first: xdist would otherwise order the files by their number of tests and
# leave long notebooks for the end); nbval runs the notebooks as the book executes them (tools/nbval_book.py),
# and the next make book uses their outputs (tools/stale.py)
test: $(STAMP)
	$(PY) -m pytest $(XDIST) --no-loadscope-reorder -p no:cacheprovider notebooks tests deltacourse tools
	@$(MAKE) --no-print-directory no-strays

unit: $(STAMP)
	$(PY) -m pytest tests deltacourse tools

# ruff as configured in pyproject.toml: the lint rules, then the formatting (check only, nothing is rewritten)
lint: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .

# the built book in headless Chromium (Debian's package, installed here when missing), two browsers at a time;
# then the built pages' generated text and equation numbers (tests/test_rendered_pages.py)
browser-test: $(STAMP)
	@command -v chromium >/dev/null || { apt-get update -qq && apt-get install -y -qq chromium >/dev/null; }
	$(PY) -m pytest -p no:cacheprovider -o addopts="" -n 2 tests/browser tests/test_rendered_pages.py

# the lecturer's edition is `make book`; these two leave the solutions out
student-notebooks: $(STAMP)
	$(PY) tools/editions.py notebooks --out student/notebooks

# an nbgrader course folder: nbgrader_config.py and source/chN, one assignment per chapter (book/lecturers.md)
assignments: $(STAMP)
	$(PY) tools/assignments.py --out _build/assignments

# grade the submissions of one assignment of that folder: nbgrader's autograde, then the verification of every code
# exercise in processes of its own, the verified points in the gradebook and _build/assignments/reports/chN.csv
JOBS ?= $(shell nproc 2>/dev/null || echo 1)
grade: $(STAMP)
	@test -n "$(ASSIGNMENT)" || { echo "usage: make grade ASSIGNMENT=chN [JOBS=$(JOBS)]"; exit 2; }
	$(BIN)/deltacourse grade _build/assignments $(ASSIGNMENT) --jobs $(JOBS)

book-student: $(STAMP)
	$(PY) tools/editions.py book --out _build/student-src
	$(STATIC) $(JB) build _build/student-src $(JB_FLAGS)
	@echo "student edition: _build/student-src/_build/html/index.html"
	@$(MAKE) --no-print-directory no-strays

notebooks: $(STAMP)
	$(PY) -m pytest $(XDIST) -p no:cacheprovider notebooks

# fail if a meshcat server or a kernel that this make command started outlived the run
no-strays:
	@$(PYTHON) tools/strays.py

# bound to 127.0.0.1 with a token; root (a container, a lab machine's admin) needs --allow-root
lab: $(STAMP)
	$(BIN)/jupyter lab --ip=127.0.0.1 $$([ "$$(id -u)" = 0 ] && echo --allow-root) notebooks

benchmarks: $(STAMP)
	for f in benchmarks/*.py; do echo "== $$f"; $(PY) $$f || exit 1; done

lock: $(STAMP)
	(echo "# Pinned versions of every dependency (make install uses it as a constraints file)."; \
	 echo "# Regenerate with: make lock"; \
	 $(PY) -m pip freeze --disable-pip-version-check | grep -v -i "^-e\|deltacourse") > constraints.txt

clean:
	rm -rf _build $(VENV) .pytest_cache student book/_vendor/node_modules
	find . -name __pycache__ -type d -prune -exec rm -rf {} +
