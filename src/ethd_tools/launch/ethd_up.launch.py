"""
``ros2 launch ethd_tools ethd_up.launch.py scenario:=fig12_smooth timing:=lockstep out:=runs``.

The launch file's old name: it includes ``ethd_bringup``'s ``ethd_up.launch.py``, with the
same arguments.
"""

import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import IncludeLaunchDescription
from launch.launch_description_sources import PythonLaunchDescriptionSource


def generate_launch_description():
    """The bring-up launch description, included."""
    up = os.path.join(get_package_share_directory('ethd_bringup'), 'launch', 'ethd_up.launch.py')
    return LaunchDescription([IncludeLaunchDescription(PythonLaunchDescriptionSource(up))])
