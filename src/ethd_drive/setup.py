"""Package set-up of ethd_drive."""

from glob import glob

from setuptools import find_packages, setup

package_name = 'ethd_drive'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/config', glob('config/*')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='ETHD maintainers',
    maintainer_email='ethd-maintainers@example.org',
    description='Drive node: CiA 402 drives over CANopen or ros2_control, emulated drives.',
    license='Apache-2.0',
    tests_require=['pytest'],
    entry_points={
        'console_scripts': [
            'drive = ethd_drive.drive_node:main',
            'emulated_drives = ethd_drive.emulator_node:main',
        ],
    },
)
