"""Package set-up of ethd_tools."""

from glob import glob

from setuptools import find_packages, setup

package_name = 'ethd_tools'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/launch', glob('launch/*.py')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='ETHD maintainers',
    maintainer_email='ethd-maintainers@example.org',
    description='ETHD tools: the ethd CLI, recorder, player, parameter client, smoke, benchmarks.',
    license='Apache-2.0',
    tests_require=['pytest'],
    entry_points={
        'console_scripts': [
            'ethd = ethd_tools.cli:main',
            'record = ethd_tools.recorder:entry',
            'play = ethd_tools.player:entry',
            'composed = ethd_bringup.composed:main',  # the old name of ethd_bringup composed
        ],
    },
)
