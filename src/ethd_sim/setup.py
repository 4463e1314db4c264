"""Package set-up of ethd_sim."""

from glob import glob

from setuptools import find_packages, setup

package_name = 'ethd_sim'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/config', glob('config/*.yaml')),
        ('share/' + package_name + '/config/sweeps', glob('config/sweeps/*.yaml')),
        ('share/' + package_name + '/launch', glob('launch/*.py')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='ETHD maintainers',
    maintainer_email='ethd-maintainers@example.org',
    description='Simulator of the device, the operator finger and the contact; headless runner.',
    license='Apache-2.0',
    tests_require=['pytest'],
    entry_points={
        'console_scripts': [
            'sim = ethd_sim.sim_node:main',
        ],
    },
)
