# Every target creates .venv on first use and installs the pinned dependencies.
VENV  := .venv
PY    := $(VENV)/bin/python
STAMP := $(VENV)/.installed

.PHONY: demo test bench system-deps clean

$(STAMP): pyproject.toml constraints.txt
	python3 -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -c constraints.txt -e '.[test]'
	touch $@

# graphviz's `dot` draws the Diagram SVGs; installed with apt-get where we may.
system-deps:
	@command -v dot >/dev/null 2>&1 || { \
	  if [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then \
	    apt-get update -qq && apt-get install -y -qq graphviz >/dev/null; \
	  else echo "note: graphviz 'dot' is missing; diagrams are written as .dot instead of .svg"; fi; }

demo: $(STAMP) system-deps
	$(VENV)/bin/esec demo

# ruff first (its rules are in pyproject.toml): a lint error fails before the slow tests.
test: $(STAMP) system-deps
	$(VENV)/bin/ruff check .
	$(PY) -m pytest -q

bench: $(STAMP)
	$(VENV)/bin/esec bench

clean:
	rm -rf $(VENV) out
