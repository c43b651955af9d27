"""ament_python package remus_mission; also installs with plain pip."""
from setuptools import find_packages, setup

package_name = 'remus_mission'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        # ros2 launch remus_mission sim.launch.py (docs/ros2-launch.md)
        ('share/' + package_name + '/launch', ['launch/sim.launch.py']),
    ],
    package_data={'remus_mission': ['data/*.yaml', 'scenarios/*.yaml', 'scenarios/*.asc']},
    install_requires=['numpy', 'pyyaml', 'mcap', 'remus_msgs_py', 'remus_dynamics', 'remus_sonar', 'remus_autopilot'],
    # remus-sim batch --executor dask (docs/cluster.md); the same extra on every worker.
    extras_require={'cluster': ['dask>=2024.1', 'distributed>=2024.1'],
                    # remus-sim run --foxglove and remus-foxglove (docs/foxglove.md)
                    'foxglove': ['foxglove-sdk>=0.30']},
    python_requires='>=3.10',
    zip_safe=True,
    maintainer='remus-sim developers',
    maintainer_email='dev@remus-sim.invalid',
    description='Scenarios, the in-process runner, the mission node, recorder, replay and the remus-sim command line.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'remus-sim = remus_mission.cli:main',
            'remus-mission = remus_mission.node:main',
            'remus-recorder = remus_mission.recording.recorder_node:main',
            'remus-foxglove = remus_mission.recording.foxglove_node:main',
        ],
    },
)
