# Two commands do all the set-up on a fresh machine: `make demo` and `make test`.
PY      := .venv/bin/python
STAMP   := .venv/.installed
SYSPKGS := libgl1 libglib2.0-0 libegl1 libgl1-mesa-dri libegl-mesa0 libgbm1 xvfb xauth chromium

.PHONY: demo test test-fast lint fuzz bench sysdeps clean

# System libraries: OpenCV's (libGL, GLib), OpenGL through EGL with Mesa's llvmpipe for headless
# rendering, and Xvfb for the window test. Installed only when missing.
sysdeps:
	@missing=""; for p in $(SYSPKGS); do dpkg -s $$p >/dev/null 2>&1 || missing="$$missing $$p"; done; \
	if [ -n "$$missing" ]; then \
	  echo "installing system packages:$$missing"; \
	  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $$missing; \
	fi

.venv:
	python3 -m venv .venv

# the package's bytecode, written once as a wheel's installer does: a fresh `wrinkles` process then
# loads it instead of compiling the sources anew (where PYTHONDONTWRITEBYTECODE is set, it would on
# every start: 0.1 s)
COMPILE := $(PY) -m compileall -q src/wrinkles

# the three.js module's dependencies (three.js, for its example page and browser tests), pinned by js/package-lock.json
JSDEPS := js/node_modules/.package-lock.json
$(JSDEPS): js/package.json js/package-lock.json
	npm ci --silent --prefix js --no-audit --no-fund

# the Khronos glTF validator (npm), for the export tests; pinned
VALIDATOR := .venv/node/node_modules/gltf-validator
$(VALIDATOR): | .venv
	npm install --silent --prefix .venv/node gltf-validator@2.0.0-dev.3.10

$(STAMP): pyproject.toml requirements-landmarks.txt | .venv
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -e ".[test,lint]"
	$(PY) -m pip install -q -r requirements-landmarks.txt
	$(PY) -m pip install -q --no-deps mediapipe==0.10.14
	$(COMPILE)
	touch $(STAMP)

# the real chain first: the demo's index.html then shows both characters
demo: sysdeps $(STAMP) $(JSDEPS)
	$(COMPILE)
	demo-data/real-chain.sh demo-out/real $(PY)
	$(PY) -m wrinkles demo -o demo-out

# the suite starts many Python processes (the CLI's tests, the real chain): let them keep the
# compiled bytecode (under .venv, even where PYTHONDONTWRITEBYTECODE is set) instead of compiling anew
BYTECODE := PYTHONDONTWRITEBYTECODE= PYTHONPYCACHEPREFIX=$(CURDIR)/.venv/pycache

test: sysdeps $(STAMP) $(VALIDATOR) $(JSDEPS)
	$(BYTECODE) $(PY) -m pytest -q -n 2 --dist loadfile

# the inner loop: no demo build, no MediaPipe, no window (markers in pyproject.toml)
test-fast: sysdeps $(STAMP) $(VALIDATOR) $(JSDEPS)
	$(BYTECODE) $(PY) -m pytest -q -n 2 -m "not slow and not landmarks"

# the full fuzz set of hostile inputs (tests/fuzz); a quick subset of it runs in `make test`
fuzz: sysdeps $(STAMP)
	WRINKLES_FUZZ=full $(PY) -m pytest -q -s tests/test_fuzz.py

lint: $(STAMP)
	.venv/bin/ruff check .
	.venv/bin/ruff format --check .
	.venv/bin/mypy

bench: sysdeps $(STAMP)
	$(COMPILE)
	$(PY) benchmarks/acquire.py
	$(PY) benchmarks/runtime.py
	$(PY) benchmarks/render.py
	$(PY) benchmarks/landmarks.py
	$(PY) benchmarks/adapt.py
	$(PY) benchmarks/uv_landmarks.py
	$(PY) benchmarks/poses.py
	$(PY) benchmarks/fit_pose.py
	$(PY) benchmarks/web.py

clean:
	rm -rf demo-out .pytest_cache benchmarks/out js/node_modules
