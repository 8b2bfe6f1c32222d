import os
from glob import glob

from setuptools import find_packages, setup

package_name = 'shape_compliance'
#: config/ and its sub-folders (YAML files; the Fast DDS profile's XML), each installed to
#: share/shape_compliance/<folder>.
CONFIG_FOLDERS = ['config'] + sorted(os.path.join('config', d) for d in os.listdir('config')
                                     if os.path.isdir(os.path.join('config', d)))

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(include=['shape_compliance', 'shape_compliance.*',
                                    'sim_bridge', 'sim_bridge.*']),
    # Each node's parameter schema (shape_compliance.params.schema reads them).
    package_data={'shape_compliance': ['params/schemas/*.yaml',
                                       'params/schemas/experiments/*.yaml'],
                  'sim_bridge': ['bridge_parameters.yaml']},
    # Every file the executables read at run time from share/ (resources.config_dir,
    # scenarios.resolve_scenario_path, the launch files); test_colcon_build checks them.
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml', 'LICENSE', 'CHANGELOG.rst']),
        (os.path.join('share', package_name, 'launch'), glob('launch/*.launch.py')),
        *[(os.path.join('share', package_name, folder),
           sorted(glob(os.path.join(folder, '*.yaml')) + glob(os.path.join(folder, '*.xml'))))
          for folder in CONFIG_FOLDERS],
        (os.path.join('share', package_name, 'foxglove'), glob('foxglove/*.json')),
        # The robots' URDFs, from sim_bridge.write_urdf (test_robot_description: fresh).
        (os.path.join('share', package_name, 'urdf'), glob('urdf/*.urdf')),
    ],
    install_requires=['setuptools', 'numpy', 'PyYAML', 'pybullet', 'mcap', 'matplotlib'],
    # Only `experiment --engine dask` / `--scheduler` needs distributed, only foxglove_view
    # and `demo --foxglove` need foxglove-sdk, only the physics engine mujoco needs mujoco
    # (imported there).
    extras_require={'dask': ['distributed'], 'foxglove': ['foxglove-sdk'],
                    'mujoco': ['mujoco']},
    zip_safe=True,
    maintainer='shape_compliance maintainers',
    maintainer_email='maintainers@shape-compliance.invalid',
    description='Shape-based compliant control for articulated robots.',
    license='Apache-2.0',
    tests_require=['pytest'],
    entry_points={
        'console_scripts': [
            'controller = shape_compliance.nodes.controller_node:main',
            'gait_planner = shape_compliance.nodes.gait_planner:main',
            'recorder = shape_compliance.nodes.recorder_node:main',
            'foxglove_view = shape_compliance.nodes.foxglove_node:main',
            'demo = shape_compliance.experiments.demo:main',
            'experiment = shape_compliance.experiments.runner:main',
            'controller_lifecycle = shape_compliance.nodes.lifecycle_controller_node:main',
            'sim_bridge = sim_bridge.bridge_node:main',
            'write_urdf = sim_bridge.write_urdf:main',
            'node_container = shape_compliance.ros_common.container:main',
        ],
    },
)
