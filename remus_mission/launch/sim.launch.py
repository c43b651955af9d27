"""``ros2 launch remus_mission sim.launch.py``: what ``remus-sim run`` starts, as ROS 2 launch.

    ros2 launch remus_mission sim.launch.py scenario:=appendix_a mode:=lockstep record:=true
    ros2 launch remus_mission sim.launch.py autopilot:=false     # start your own autopilot

The node table is not written here: at launch time an OpaqueFunction resolves the arguments and
asks :mod:`remus_mission.launch.launch_description`, which calls ``remus-sim run``'s own
functions (``orchestrate.node_specs``, ``recorder_spec.recorder_process``). They write the run
folder (resolved scenario, every params file) and give each process's package, executable,
``--ros-args`` and lockstep role; each becomes a ``launch_ros`` Node with the run's environment
(a free ROS domain id, held for the launch, and localhost-only discovery). A watcher writes
``summary.json`` once the mission node has written ``mission.json``; then the recorder is sent
SIGINT first (it closes its bag while every publisher is still up) and the launch shuts down.
Any required process exiting before that shuts the launch down too. ``ros2 launch
remus_mission sim.launch.py --show-args`` lists the arguments (docs/ros2-launch.md).
"""
from __future__ import annotations

RECORDER_STOP_DEADLINE = 8.0
"""Seconds the stop-first processes (the recorder) get after the mission's end before the launch
shuts down anyway (``remus-sim run``: 5 s after SIGINT, then 3 s after SIGTERM)."""


def generate_launch_description():  # noqa: D103 (the module docstring says it)
    from launch import LaunchDescription
    from launch.actions import DeclareLaunchArgument, OpaqueFunction

    from remus_mission.launch.launch_description import ARGUMENTS

    return LaunchDescription([
        *(DeclareLaunchArgument(a.name, default_value=a.default, description=a.description)
          for a in ARGUMENTS),
        OpaqueFunction(function=launch_setup),
    ])


def launch_setup(context, *args, **kwargs):
    """The run's actions, from the resolved launch arguments (called by the OpaqueFunction)."""
    import signal

    from launch.actions import (EmitEvent, ExecuteProcess, LogInfo, RegisterEventHandler, Shutdown,
                                TimerAction)
    from launch.event_handlers import OnProcessExit, OnShutdown
    from launch.events import matches_action
    from launch.events.process import SignalProcess
    from launch.substitutions import LaunchConfiguration
    from launch_ros.actions import Node

    from remus_mission.launch.launch_description import ARGUMENTS, inputs_from_arguments, prepare

    values = {a.name: LaunchConfiguration(a.name).perform(context) for a in ARGUMENTS}
    plan, lock = prepare(inputs_from_arguments(values))
    nodes = {e.name: Node(package=e.package, executable=e.executable, exec_name=e.name,
                          ros_arguments=list(e.ros_arguments), env={**plan.env, **e.env},
                          output='screen')
             for e in plan.entries}
    actions = [LogInfo(msg=f'run folder {plan.run_dir} (ROS domain {plan.domain_id}, {plan.mode}; '
                           f'lockstep participants: {", ".join(plan.participants) or "none"})'),
               # holds the domain id for the launch's lifetime, frees it at the end
               RegisterEventHandler(OnShutdown(on_shutdown=lambda event, ctx: lock.release()))]
    for e in plan.entries:
        if e.required:
            actions.append(RegisterEventHandler(OnProcessExit(
                target_action=nodes[e.name],
                on_exit=[Shutdown(reason=f'{e.name} exited')])))
    first = [nodes[e.name] for e in plan.entries if e.stop_first]
    watcher_argv = plan.watcher_argv()
    if watcher_argv:
        watcher = ExecuteProcess(cmd=list(watcher_argv), name='mission-watcher', output='screen',
                                 env=dict(plan.env))
        at_end = [EmitEvent(event=SignalProcess(signal_number=signal.SIGINT,
                                                process_matcher=matches_action(n))) for n in first]
        at_end.append(TimerAction(period=RECORDER_STOP_DEADLINE if first else 0.0,
                                  actions=[Shutdown(reason='the mission ended')]))
        actions += [watcher, RegisterEventHandler(OnProcessExit(target_action=watcher, on_exit=at_end))]
    actions += list(nodes.values())  # in the plan's order: the dynamics, which owns time, last
    return actions
