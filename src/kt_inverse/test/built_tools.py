"""What the Python tests of kt_inverse share: the path of a tool built in the workspace (devel or install space). The
tests import it from their own folder (kt_add_pyunit runs them by path)."""
from catkin.find_in_workspaces import find_in_workspaces


def find_tool(package, name):
    """The built executable `name` of `package`; AssertionError when it is not built (a test of it must not pass)."""
    found = find_in_workspaces(['libexec'], project=package, path=name, first_match_only=True)
    assert found, '%s (%s) is not built in this workspace' % (name, package)
    return found[0]
