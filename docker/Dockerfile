# remus-sim in a container: the ROS 2 Jazzy wheels from PyPI, no ROS distribution needed.
#   docker build -f docker/Dockerfile --target runtime -t remus-sim .
#   docker run --rm remus-sim local --json          # in-process run
#   docker run --rm remus-sim scenarios
#   docker build -f docker/Dockerfile --target test .   # also runs the checks below, in the build
# BASE is any image with CPython 3.10-3.13 as python3 (e.g. python:3.12-slim-bookworm, ros:jazzy,
# or the Debian bookworm base docker/check makes with debootstrap); where python3 has no venv
# module, it is installed with apt. The image installs with the same scripts/bootstrap that CI
# runs on every change. docker/check builds both stages with podman (docker/README.md).
ARG BASE=python:3.12-slim-bookworm
FROM ${BASE} AS runtime

ENV PIP_NO_CACHE_DIR=1 \
    PIP_DISABLE_PIP_VERSION_CHECK=1 \
    REMUS_VENV=/opt/venv \
    PATH=/opt/venv/bin:$PATH \
    ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST

# What the base may lack: python3's venv/ensurepip (Debian's or Ubuntu's own python3, ros:jazzy)
# and procps (ps, kill: the README's `ps -o comm`, and the tests stop nodes with kill).
RUN missing=""; \
    python3 -c 'import ensurepip, venv' 2>/dev/null || missing="python3 python3-venv python3-pip"; \
    command -v ps >/dev/null || missing="$missing procps"; \
    if [ -n "$missing" ]; then \
      apt-get update \
      && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends $missing \
      && rm -rf /var/lib/apt/lists/*; \
    fi

# PIP_CERT: a CA bundle for pip where a TLS-inspecting proxy sits between the build and PyPI
# (docker/check mounts the host's there); unset by default, and never part of the image.
ARG PIP_CERT
WORKDIR /opt/remus-sim
COPY requirements.txt requirements-dev.txt ./
COPY scripts/ scripts/
COPY remus_msgs_py/ remus_msgs_py/
COPY remus_dynamics/ remus_dynamics/
COPY remus_sonar/ remus_sonar/
COPY remus_autopilot/ remus_autopilot/
COPY remus_mission/ remus_mission/
RUN scripts/bootstrap \
 && (id -u remus >/dev/null 2>&1 || useradd --create-home --uid 1000 remus) \
 && mkdir -p /runs && chown remus /runs
# the rest of the tree (tests, bench, docs, mypy.ini, docker/ ...; .dockerignore leaves out .git,
# .venv and runs), after the install so that editing it does not reinstall
COPY . .
RUN chown -R remus /opt/remus-sim

USER remus
WORKDIR /runs
ENTRYPOINT ["remus-sim"]
CMD ["local"]

# The checks, run inside the image while it is built (containers cannot be started on the
# machine this is developed on). Each RUN is one check; a failing one fails the build.
FROM runtime AS test
SHELL ["/bin/bash", "-o", "pipefail", "-c"]
ENV REMUS_CHECK=/home/remus/check
# the suite's own tools beyond the runtime's: tests/launch/test_prefix.py splits `ip netns exec`
USER root
RUN command -v ip >/dev/null || { apt-get update \
      && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends iproute2 \
      && rm -rf /var/lib/apt/lists/*; }
USER remus
WORKDIR /opt/remus-sim
RUN mkdir -p $REMUS_CHECK \
 && remus-sim scenarios > $REMUS_CHECK/scenarios.txt \
 && remus-sim local --json | tee $REMUS_CHECK/local.json \
 && echo "check: remus-sim local --json: ok" | tee -a $REMUS_CHECK/report.txt
RUN remus-sim run appendix_a --json --run-dir $REMUS_CHECK/run | tee $REMUS_CHECK/run.json \
 && cat $REMUS_CHECK/run/launcher.log \
 && remus-sim info $REMUS_CHECK/run/run.mcap | tee $REMUS_CHECK/info.txt \
 && python -c 'import json, sys; a, b = (json.load(open(f)) for f in sys.argv[1:]); sys.exit(a != b)' \
      $REMUS_CHECK/local.json $REMUS_CHECK/run.json \
 && echo "check: remus-sim run appendix_a --json (lockstep, recorded): ok, summary equals local" \
      | tee -a $REMUS_CHECK/report.txt
# compose.yaml's services as processes (docker/compose_smoke.py): same commands and DDS settings
RUN ROS_DOMAIN_ID=${REMUS_SMOKE_DOMAIN:-187} \
    python docker/compose_smoke.py docker/compose.yaml --logs $REMUS_CHECK/compose-logs \
      --expect $REMUS_CHECK/local.json \
 && remus-sim info /runs/compose/run.mcap | tee $REMUS_CHECK/compose-info.txt \
 && echo "check: docker/compose.yaml services as processes: ok, summary equals local" \
      | tee -a $REMUS_CHECK/report.txt
RUN start=$(date +%s); \
    scripts/test -q -p no:cacheprovider -rs 2>&1 | tee $REMUS_CHECK/pytest.txt; \
    rc=$?; echo "check: scripts/test -q -p no:cacheprovider: exit $rc in $(( $(date +%s) - start )) s; $(tail -n 1 $REMUS_CHECK/pytest.txt)" \
      | tee -a $REMUS_CHECK/report.txt; exit $rc
