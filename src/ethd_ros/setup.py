"""Package set-up of ethd_ros."""

from setuptools import find_packages, setup

package_name = 'ethd_ros'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='ETHD maintainers',
    maintainer_email='ethd-maintainers@example.org',
    description='ETHD rclpy helpers: validated parameters, QoS, lockstep tick gate, node main.',
    license='Apache-2.0',
    tests_require=['pytest'],
)
