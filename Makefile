# Every target creates .venv on first use and installs the pinned dependencies.
VENV  := .venv
PY    := $(VENV)/bin/python
STAMP := $(VENV)/.installed

.PHONY: demo test bench system-deps browser-deps clean

$(STAMP): pyproject.toml constraints.txt
	python3 -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -c constraints.txt -e '.[test]'
	touch $@

# System packages, installed with apt-get where we may: graphviz's `dot` draws the
# Diagram SVGs; Debian's chromium is the browser of the human experiment's test
# (Playwright drives it; its own browser download is not used).
# $(call apt_get,PROBE,PACKAGE,WITHOUT IT)
apt_get = @$(1) >/dev/null 2>&1 || { \
  if [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then \
    apt-get update -qq && apt-get install -y -qq $(2) >/dev/null; \
  else echo "note: $(2) is missing (apt-get install $(2) as root): $(3)"; fi; }

system-deps:
	$(call apt_get,command -v dot,graphviz,diagrams are written as .dot instead of .svg)

browser-deps:
	$(call apt_get,test -x /usr/bin/chromium,chromium,the browser test is skipped)

demo: $(STAMP) system-deps
	$(VENV)/bin/esec demo

# ruff first (its rules are in pyproject.toml): a lint error fails before the slow tests.
test: $(STAMP) system-deps browser-deps
	$(VENV)/bin/ruff check .
	$(PY) -m pytest -q

bench: $(STAMP)
	$(VENV)/bin/esec bench

clean:
	rm -rf $(VENV) out
