# Two entry points (see README): `make serve` runs the player, `make test` runs every test
# (ruff, the web's unit tests under node --test, then pytest).
# Both set up what they need first: a project-local .venv, node_modules, the web build.
PY := .venv/bin/python
STAMP := .venv/.installed

.PHONY: setup serve test lint bench clean

WEB_SOURCES := $(shell find web/src web/public web/*.html vite.config.js -type f 2>/dev/null)

setup: $(STAMP) node_modules/.installed web/dist/.built

$(STAMP): pyproject.toml
	bash scripts/system-deps.sh
	python3 -m venv .venv
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -e '.[dev,blender,queue]'
	touch $@

node_modules/.installed: package.json package-lock.json
	npm ci --no-audit --no-fund
	touch $@

web/dist/.built: node_modules/.installed $(WEB_SOURCES)
	npm run build
	touch $@

serve: setup
	$(PY) -m mms_player.cli serve

test: setup
	$(PY) -m ruff check .
	npm test
	$(PY) -m pytest -q

lint: setup
	$(PY) -m ruff check .

bench: setup
	for f in bench/bench_*.py; do $(PY) $$f || exit 1; done

clean:
	rm -rf .venv node_modules web/dist
