from glob import glob

from setuptools import find_packages, setup

package_name = "pitch_model"

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml", *glob("data/*.yaml")]),
        ("share/" + package_name + "/config", glob("config/*.yaml")),
        ("share/" + package_name + "/launch", glob("launch/*.launch.py")),
    ],
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="pitch-sim developers",
    maintainer_email="pitch-sim@users.noreply.github.com",
    description="The pitcher model and the node serving its Pinocchio dynamics.",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "model_node = pitch_model.node.model_node:main",
            "describe = pitch_model.node.describe:main",
            "export_opensim = pitch_model.core.opensim_export:main",
        ],
    },
)
