"""ament_python package remus_dynamics; also installs with plain pip."""
from setuptools import find_packages, setup

package_name = 'remus_dynamics'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ],
    package_data={'remus_dynamics': ['data/*.yaml']},
    install_requires=['numpy', 'pyyaml', 'remus_msgs_py'],
    python_requires='>=3.10',
    zip_safe=True,
    maintainer='remus-sim developers',
    maintainer_email='dev@remus-sim.invalid',
    description='REMUS 100 horizontal-plane steering model (Fodrea 2002, Chapter II) and the dynamics node that owns simulation time.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'remus-dynamics = remus_dynamics.node:main',
        ],
    },
)
