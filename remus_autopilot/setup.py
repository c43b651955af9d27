"""ament_python package remus_autopilot; also installs with plain pip."""
from setuptools import find_packages, setup

package_name = 'remus_autopilot'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ],
    package_data={'remus_autopilot': ['data/*.yaml']},
    install_requires=['numpy', 'pyyaml', 'remus_msgs_py', 'remus_dynamics'],
    python_requires='>=3.10',
    zip_safe=True,
    maintainer='remus-sim developers',
    maintainer_email='dev@remus-sim.invalid',
    description='Line-of-sight guidance, sliding-mode heading control and fuzzy obstacle avoidance (Fodrea 2002, Chapters III-IV) and the autopilot node.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'remus-autopilot = remus_autopilot.node:main',
        ],
    },
)
