"""Rigid transforms and inertia bookkeeping used by the builder (numpy, build time only)."""

from __future__ import annotations

import dataclasses

import mujoco
import numpy as np


def rot_x(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rot_y(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rot_z(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rpy(r: float, p: float, y: float) -> np.ndarray:
    """URDF fixed-axis roll-pitch-yaw: R = Rz(y)·Ry(p)·Rx(r)."""
    return rot_z(y) @ rot_y(p) @ rot_x(r)


def frame_from_axes(z: np.ndarray, x_hint: np.ndarray) -> np.ndarray:
    """Rotation whose z column is `z` and whose x column is `x_hint` made orthogonal to it."""
    z = np.asarray(z, float) / np.linalg.norm(z)
    x = np.asarray(x_hint, float) - np.dot(x_hint, z) * z
    if np.linalg.norm(x) < 1e-9:
        raise ValueError(f"x_hint {x_hint} is parallel to z {z}")
    x = x / np.linalg.norm(x)
    return np.stack([x, np.cross(z, x), z], axis=1)


def quat(rot: np.ndarray) -> list[float]:
    """MuJoCo (w, x, y, z) quaternion of a rotation matrix, rounded for deterministic XML."""
    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, np.asarray(rot, float).reshape(-1))
    if q[0] < 0:
        q = -q
    return [round(float(v), 9) + 0.0 for v in q]


def vec(v) -> list[float]:
    return [round(float(x), 9) + 0.0 for x in v]


@dataclasses.dataclass(frozen=True)
class Transform:
    """Pose of a frame in its parent: x_parent = rot @ x_child + pos."""

    rot: np.ndarray
    pos: np.ndarray

    @staticmethod
    def identity() -> Transform:
        return Transform(np.eye(3), np.zeros(3))

    @staticmethod
    def of(xyz, rot: np.ndarray | None = None) -> Transform:
        return Transform(
            np.eye(3) if rot is None else np.asarray(rot, float), np.asarray(xyz, float)
        )

    def __matmul__(self, other: Transform) -> Transform:
        return Transform(self.rot @ other.rot, self.rot @ other.pos + self.pos)

    def apply(self, point) -> np.ndarray:
        return self.rot @ np.asarray(point, float) + self.pos


def inertia_matrix(i6) -> np.ndarray:
    ixx, iyy, izz, ixy, ixz, iyz = i6
    return np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])


@dataclasses.dataclass
class Lump:
    """Sum of rigid parts in one body frame: mass, mass-weighted COM and inertias at their COMs."""

    masses: list = dataclasses.field(default_factory=list)
    coms: list = dataclasses.field(default_factory=list)
    inertias: list = dataclasses.field(default_factory=list)

    def add(self, mass: float, com, inertia_at_com: np.ndarray) -> None:
        self.masses.append(float(mass))
        self.coms.append(np.asarray(com, float))
        self.inertias.append(np.asarray(inertia_at_com, float))

    def add_part(self, frame: Transform, mass: float, com_local, i6_local) -> None:
        """Adds a part given in its own frame, placed at `frame` in this body."""
        rot = frame.rot
        self.add(mass, frame.apply(com_local), rot @ inertia_matrix(i6_local) @ rot.T)

    def total(self) -> tuple[float, np.ndarray, np.ndarray]:
        """(mass, com, inertia about com) by the parallel-axis theorem:
        I = Σ_p [I_p + m_p (|d_p|² E − d_p d_pᵀ)], d_p = c_p − c."""
        m = sum(self.masses)
        c = sum(mi * ci for mi, ci in zip(self.masses, self.coms, strict=True)) / m
        total = np.zeros((3, 3))
        for mi, ci, ii in zip(self.masses, self.coms, self.inertias, strict=True):
            d = ci - c
            total += ii + mi * (np.dot(d, d) * np.eye(3) - np.outer(d, d))
        return m, c, total
