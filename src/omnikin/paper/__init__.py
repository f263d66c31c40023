"""The paper and beyond it: the reproduction of Figures 7–12 with its claims report
(:mod:`~omnikin.paper.reproduction`), the same scenarios at a real robot's limits
(:mod:`~omnikin.paper.real_robot`) and the controller comparison behind ``omnikin compare``
(:mod:`~omnikin.paper.comparison`).
"""
