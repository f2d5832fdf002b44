"""Demonstration observations as a model sees them: VecNormalize applied, in the dtype the policy takes, on the device."""

from __future__ import annotations

from typing import Any

import numpy as np
import torch as th
from stable_baselines3.common.base_class import BaseAlgorithm

from sb3_demos.data.demos import DemoDataset, Observations, take_rows

__all__ = ["as_model_dtype", "as_tensor", "prepare_observations", "take_rows", "update_vec_normalize"]


def as_model_dtype(observations: Any) -> Any:
    """Floating-point observations as float32; integer ones (uint8 images, Discrete, MultiBinary) unchanged.

    SB3's policies cast integer observations themselves, per batch (``preprocess_obs``: images
    scaled to [0, 1], Discrete one-hot encoded), so a uint8 dataset stays uint8 on the device.

    :param observations: an array, or a dict of arrays
    :return: the converted array(s)
    """
    if isinstance(observations, dict):
        return {key: as_model_dtype(value) for key, value in observations.items()}
    array = np.asarray(observations)
    return array.astype(np.float32) if np.issubdtype(array.dtype, np.floating) else array


def as_tensor(observations: Any, device: th.device) -> Any:
    """Tensors on ``device`` of an array, or of every entry of a dict of them."""
    if isinstance(observations, dict):
        return {key: th.as_tensor(value, device=device) for key, value in observations.items()}
    return th.as_tensor(observations, device=device)


def update_vec_normalize(model: BaseAlgorithm, observations: Observations) -> None:
    """Add raw observations to the observation statistics of the model's ``VecNormalize`` (if it normalises them).

    :param model: the model whose env holds the statistics
    :param observations: a batch of raw observations (a dict of arrays for Dict observations)
    """
    vec_normalize = model.get_vec_normalize_env()
    if vec_normalize is None or not vec_normalize.norm_obs:
        return
    if isinstance(observations, dict):
        for key in vec_normalize.norm_obs_keys or []:
            vec_normalize.obs_rms[key].update(np.asarray(observations[key], dtype=np.float32))  # type: ignore[index]
    else:
        vec_normalize.obs_rms.update(np.asarray(observations, dtype=np.float32))  # type: ignore[union-attr]


def prepare_observations(model: BaseAlgorithm, dataset: DemoDataset, init_vec_normalize: bool = True) -> Observations:
    """Demonstration observations as the model's actor will see them (VecNormalize applied).

    :param model: the model whose env defines the normalisation
    :param dataset: the demonstrations (Box or Dict observations)
    :param init_vec_normalize: first update the ``VecNormalize`` statistics with these observations
    :return: the observations (a dict of arrays for Dict observations): float32, or their own
        integer dtype where nothing normalises them (:func:`as_model_dtype`)
    """
    observations: Observations = as_model_dtype(dataset.observations)
    vec_normalize = model.get_vec_normalize_env()
    if vec_normalize is not None and vec_normalize.norm_obs:
        if init_vec_normalize:
            update_vec_normalize(model, observations)
        return as_model_dtype(vec_normalize.normalize_obs(observations))
    return observations
