# The Python package kt_cosserat_sim (python/kt_cosserat_sim/: output_file, the Python tools' file writer, input_file,
# their reader), for catkin_python_setup(): importable from the devel space after `source devel/setup.bash`, installed
# with the package.
# Not for running by hand (catkin calls it).
from setuptools import setup

from catkin_pkg.python_setup import generate_distutils_setup

setup(**generate_distutils_setup(packages=['kt_cosserat_sim'], package_dir={'': 'python'}))
