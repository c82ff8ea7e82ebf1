# Thin wrapper over CMake. `make demo` and `make test` work on a fresh Debian 12 machine: they
# install the missing Debian packages first (as root, or through sudo).

BUILD_DIR ?= build
JOBS ?= $(shell nproc)
# Debian packages the build needs; `make deps` installs whichever are missing.
DEB_PACKAGES := build-essential cmake pkg-config git \
  libeigen3-dev libopencv-dev libceres-dev libyaml-cpp-dev libspdlog-dev nlohmann-json3-dev \
  libcli11-dev libgtest-dev libgmock-dev libbenchmark-dev libusb-1.0-0-dev libv4l-dev zlib1g-dev \
  librosbag-storage-dev libsensor-msgs-dev libstd-msgs-dev libgeometry-msgs-dev pluginlib-dev \
  libclass-loader-dev librcpputils-dev \
  iceoryx libiceoryx-posh-dev libiceoryx-hoofs-dev libiceoryx-binding-c-dev libacl1-dev cyclonedds-dev cyclonedds-tools \
  libsystemd-dev systemd coinor-libcbc-dev jq
# CI builds with -Werror.
CMAKE_ARGS ?= $(if $(filter true,$(CI)),-DLONGMAP_WERROR=ON,)

.PHONY: deps configure build test test-long demo clean

deps:
	@missing=""; \
	for p in $(DEB_PACKAGES); do \
	  dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q "install ok installed" || missing="$$missing $$p"; \
	done; \
	if [ -n "$$missing" ]; then \
	  echo "make deps: installing$$missing"; \
	  if [ "$$(id -u)" -eq 0 ]; then sudo=""; else sudo="sudo"; fi; \
	  $$sudo apt-get update && \
	  DEBIAN_FRONTEND=noninteractive $$sudo apt-get install -y --no-install-recommends $$missing; \
	fi

configure:
	cmake -S . -B $(BUILD_DIR) $(CMAKE_ARGS)

build: configure
	cmake --build $(BUILD_DIR) -j$(JOBS)

test: deps
	$(MAKE) build
	cd $(BUILD_DIR) && ctest --output-on-failure -j$(JOBS) -LE long

# Tests labelled "long" (minutes each: longmapd's resident memory over a long replay).
test-long: deps
	$(MAKE) build
	cd $(BUILD_DIR) && ctest --output-on-failure -L long

# Simulate a 4-session city, ingest three sessions, build and summarize the map, replay the fourth
# through longmapd (tests/demo/run_demo.sh). Outputs and the JSON report land in $(DEMO_DIR).
DEMO_DIR ?= out/demo
demo: deps
	$(MAKE) build
	tests/demo/run_demo.sh $(BUILD_DIR) $(DEMO_DIR)

clean:
	rm -rf $(BUILD_DIR)
