"""Demonstrations and the experts that make them.

``demos`` (the ``.npz`` file format, ``DemoDataset``), ``minari_datasets`` (``minari:<dataset_id>``),
``recipes`` (collect-once YAML recipes, ``load_demos``, ``save_demos``), ``collection``
(``collect_demos``), ``experts`` (``load_expert``: ``ik``, ``fetch``, ``module:attr``, a saved model),
``info`` (``sb3-demos info``'s text) and ``locks`` (the recipes' file lock).
"""
