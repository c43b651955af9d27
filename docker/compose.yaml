# remus-sim's node suite, one container per node, on one bridge network (docker/README.md).
#   mkdir -p runs && docker compose -f docker/compose.yaml up --build --exit-code-from summary
#   docker compose -f docker/compose.yaml run --rm test          # the test suite, headless
# `params` writes the run folder (runs/compose/ on the host) as `remus-sim run` does before it
# starts the nodes: scenario.yaml and every <node>.params.yaml; each node service starts its
# console script with that file, as the launcher does. `summary` waits for the mission node's
# mission.json, prints the run's summary JSON and exits; --exit-code-from then stops the rest
# (SIGINT; the recorder closes its bag). Pick the scenario with SCENARIO=figure_eight, the
# domain with ROS_DOMAIN_ID; REMUS_UID/REMUS_GID should own ../runs (default 1000:1000).
# docker/compose_smoke.py starts these same services' commands as processes in the image build.

x-node: &node
  image: remus-sim
  user: "${REMUS_UID:-1000}:${REMUS_GID:-1000}"
  networks: [remus]
  volumes:
    - ${REMUS_RUNS:-../runs}:/runs
  environment: &env
    ROS_DOMAIN_ID: "${ROS_DOMAIN_ID:-42}"
    ROS_AUTOMATIC_DISCOVERY_RANGE: SUBNET
    # UDP only: the containers have separate /dev/shm, and Fast DDS must not try shared memory
    FASTDDS_BUILTIN_TRANSPORTS: UDPv4
    ROS_HOME: /tmp/remus-ros
    PYTHONUNBUFFERED: "1"
  stop_signal: SIGINT
  stop_grace_period: 10s
  depends_on:
    params:
      condition: service_completed_successfully

services:
  params:
    build:
      context: ..
      dockerfile: docker/Dockerfile
      target: runtime
    image: remus-sim
    user: "${REMUS_UID:-1000}:${REMUS_GID:-1000}"
    network_mode: none
    volumes:
      - ${REMUS_RUNS:-../runs}:/runs
    environment: *env
    entrypoint: ["python", "/opt/remus-sim/docker/compose_run.py", "params"]
    command: ["${SCENARIO:-appendix_a}", "--mode", "lockstep", "--run-dir", "/runs/compose", "--force"]

  remus-mission:
    <<: *node
    entrypoint: ["remus-mission"]
    command: ["--ros-args", "--params-file", "/runs/compose/mission.params.yaml"]

  remus-autopilot:
    <<: *node
    entrypoint: ["remus-autopilot"]
    command: ["--ros-args", "--params-file", "/runs/compose/autopilot.params.yaml"]

  remus-sonar:
    <<: *node
    entrypoint: ["remus-sonar"]
    command: ["--ros-args", "--params-file", "/runs/compose/sonar.params.yaml"]

  remus-recorder:
    <<: *node
    entrypoint: ["remus-recorder"]
    command: ["--ros-args", "--params-file", "/runs/compose/recorder.params.yaml"]

  remus-dynamics:
    <<: *node
    entrypoint: ["remus-dynamics"]
    command: ["--ros-args", "--params-file", "/runs/compose/dynamics.params.yaml"]
    depends_on:  # started last, as the launcher does; it waits for its lockstep peers anyway
      params:
        condition: service_completed_successfully
      remus-mission:
        condition: service_started
      remus-autopilot:
        condition: service_started
      remus-sonar:
        condition: service_started
      remus-recorder:
        condition: service_started

  summary:
    image: remus-sim
    user: "${REMUS_UID:-1000}:${REMUS_GID:-1000}"
    network_mode: none
    volumes:
      - ${REMUS_RUNS:-../runs}:/runs
    environment: *env
    depends_on:
      params:
        condition: service_completed_successfully
    entrypoint: ["python", "/opt/remus-sim/docker/compose_run.py", "wait"]
    command: ["/runs/compose", "--json"]

  test:
    image: remus-sim
    profiles: [test]
    network_mode: none
    user: "1000:1000"
    working_dir: /opt/remus-sim
    environment:
      ROS_HOME: /tmp/remus-ros
    entrypoint: ["scripts/test"]
    command: ["-q", "-p", "no:cacheprovider"]

networks:
  remus:
    driver: bridge
