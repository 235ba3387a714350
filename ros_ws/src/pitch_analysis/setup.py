from glob import glob

from setuptools import find_packages, setup

package_name = "pitch_analysis"

setup(
    name=package_name,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + package_name]),
        ("share/" + package_name, ["package.xml", *glob("data/*.yaml")]),
        ("share/" + package_name + "/config", glob("config/*.yaml") + glob("config/*.policy.xml")),
        ("share/" + package_name + "/launch", glob("launch/*.launch.py")),
    ],
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="pitch-sim developers",
    maintainer_email="pitch-sim@users.noreply.github.com",
    description="Elbow compression and UCL load of solved pitches; MCAP and Rerun recordings, figures, replay.",
    license="Apache-2.0",
    entry_points={"console_scripts": [
        "analysis_node = pitch_analysis.node.analysis_node:main",
        "replay = pitch_analysis.node.replay:main",
        "measured_loads = pitch_analysis.node.measured_loads:main",
        "opensim_loads = pitch_analysis.node.opensim_loads:main",
    ]},
)
