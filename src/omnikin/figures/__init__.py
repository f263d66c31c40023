"""Figures: a run's panels (:mod:`~omnikin.figures.run`), the limits figures
(:mod:`~omnikin.figures.limits`), a robot's drawing (:mod:`~omnikin.figures.robot`) and
animations (:mod:`~omnikin.figures.animation`).

Every function takes ``ax=`` or returns a :class:`matplotlib.figure.Figure` and never calls
``plt.show()``; matplotlib loads only when one of these modules is imported.
"""
