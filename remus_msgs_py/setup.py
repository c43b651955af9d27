"""ament_python package remus_msgs_py; also installs with plain pip."""
from setuptools import find_packages, setup

package_name = 'remus_msgs_py'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ],
    package_data={'remus_msgs_py': ['data/*.xml', 'data/share/tf2_msgs/msg/*']},
    install_requires=['numpy'],
    python_requires='>=3.10',
    zip_safe=True,
    maintainer='remus-sim developers',
    maintainer_email='dev@remus-sim.invalid',
    description='The remus-sim topic contract: topic names, types, QoS, frames, units and the NED<->ENU/FLU conversions every node imports.',
    license='Apache-2.0',
)
