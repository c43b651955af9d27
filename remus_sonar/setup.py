"""ament_python package remus_sonar; also installs with plain pip."""
from setuptools import find_packages, setup

package_name = 'remus_sonar'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ],
    package_data={'remus_sonar': ['data/*.yaml']},
    install_requires=['numpy', 'pyyaml', 'remus_msgs_py'],
    python_requires='>=3.10',
    zip_safe=True,
    maintainer='remus-sim developers',
    maintainer_email='dev@remus-sim.invalid',
    description='Synthetic 2-D forward-look sonar (Fodrea 2002, Chapter IV) and its node.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'remus-sonar = remus_sonar.node:main',
            'remus-sonar-detector = remus_sonar.detector_node:main',
        ],
    },
)
