"""The :class:`Eigenbasis` value and its verified ``.npz`` file.

A basis file holds eigenvalues (k,), eigenvectors (n, k), the mass (its diagonal (n,) when
diagonal, else its CSR arrays), the residual and JSON metadata with a sha256 of the arrays, so
that a truncated or corrupted cache file is recognised when it is read instead of yielding a
wrong number.
"""

from __future__ import annotations

import hashlib
import json
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import scipy.sparse as sp

from shaperep.errors import DataError, NumericalError
from shaperep.io import atomic_path


def diagonal_of(matrix: sp.spmatrix) -> np.ndarray | None:
    """The diagonal (n,) of a sparse matrix that has no off-diagonal entries, else None."""
    n = matrix.shape[0]
    if (sp.issparse(matrix) and matrix.format == "csr" and matrix.shape == (n, n)
            and matrix.nnz == n and np.array_equal(matrix.indptr, np.arange(n + 1))
            and np.array_equal(matrix.indices, np.arange(n))):
        return matrix.data.copy()  # the lumped mass as the package stores it: no conversion
    coo = sp.coo_matrix(matrix)
    return coo.diagonal() if np.all(coo.row == coo.col) else None


def scaled_gram(sqrt_weights: np.ndarray, columns: np.ndarray) -> np.ndarray:
    """ΦᵀDΦ = (D^½Φ)ᵀ(D^½Φ) (k, k) for ``sqrt_weights`` = √diag(D) (n,) and Φ (n, k).

    One SYRK (NumPy's matmul sees one operand the transpose of the other and mirrors the
    triangle): half the flops of the GEMM Φᵀ(DΦ), and symmetric by construction.
    """
    scaled = sqrt_weights[:, None] * columns
    return scaled.T @ scaled


@dataclass(frozen=True, eq=False)
class Eigenbasis:
    """The first k eigenpairs of S φ = λ M φ.

    Attributes
    ----------
    eigenvalues : (k,) float64, ascending, in the units of S / M (L⁻² for the cotangent
        stiffness with a Voronoi mass on a mesh in length unit L).
    eigenvectors : (n, k) float64, M-orthonormal: Φᵀ M Φ = I.
    mass : (n, n) sparse SPD, the M the basis is orthonormal in.
    residual : max over j of the relative residual ‖Sφ − λMφ‖ / ‖Sφ‖.
    solver : name of the solver that produced it.
    seconds : wall time of the solve (or of the search that produced it).
    info : provenance (mesh, method, parameters, α search, ...), JSON-serialisable.
    """

    eigenvalues: np.ndarray
    eigenvectors: np.ndarray
    mass: sp.csr_matrix
    residual: float
    solver: str = ""
    seconds: float = 0.0
    info: dict[str, Any] = field(default_factory=dict)

    @property
    def k(self) -> int:
        return int(self.eigenvalues.shape[0])

    @property
    def n(self) -> int:
        return int(self.eigenvectors.shape[0])

    def prefix(self, k: int) -> Eigenbasis:
        """The first k eigenpairs (a basis of size k_max serves every k ≤ k_max)."""
        if not 1 <= k <= self.k:
            raise NumericalError(f"k = {k} is outside [1, {self.k}] for this basis")
        return Eigenbasis(self.eigenvalues[:k], self.eigenvectors[:, :k], self.mass,
                          self.residual, self.solver, self.seconds, dict(self.info))

    def with_info(self, **info: Any) -> Eigenbasis:
        """The same basis with ``info`` entries added (or replaced)."""
        return Eigenbasis(self.eigenvalues, self.eigenvectors, self.mass, self.residual,
                          self.solver, self.seconds, {**self.info, **info})

    def _arrays(self) -> dict[str, np.ndarray]:
        mass = sp.csr_matrix(self.mass)
        arrays = {"eigenvalues": np.ascontiguousarray(self.eigenvalues, dtype=np.float64),
                  "eigenvectors": np.ascontiguousarray(self.eigenvectors, dtype=np.float64)}
        diag = diagonal_of(mass)
        if diag is not None:
            arrays["mass"] = np.ascontiguousarray(diag, dtype=np.float64)
        else:
            arrays.update(mass_data=mass.data, mass_indices=mass.indices,
                          mass_indptr=mass.indptr)
        return arrays

    def save(self, path: str | Path) -> None:
        """Write the ``.npz`` atomically (exactly at ``path``, whatever its suffix)."""
        arrays = self._arrays()
        meta = {"solver": self.solver, "seconds": self.seconds, **self.info,
                "sha256": _checksum(arrays)}
        with atomic_path(path) as tmp, open(tmp, "wb") as fh:
            np.savez(fh, residual=np.array(self.residual),
                     metadata=np.array(json.dumps(meta, sort_keys=True)), **arrays)

    @classmethod
    def load(cls, path: str | Path) -> Eigenbasis:
        """Read and verify a basis file; a corrupt or truncated one is a one-line DataError."""
        try:
            with np.load(path, allow_pickle=False) as z:
                arrays = {name: z[name] for name in z.files}
        except (OSError, ValueError, EOFError, zipfile.BadZipFile, KeyError) as exc:
            raise DataError(f"{path}: not a readable basis file ({_first_line(exc)}); delete "
                            "it to have it rebuilt") from None
        try:
            meta = json.loads(str(arrays.pop("metadata")))
            residual = float(arrays.pop("residual"))
            lam, phi = arrays["eigenvalues"], arrays["eigenvectors"]
        except (KeyError, ValueError, TypeError) as exc:
            raise DataError(f"{path}: basis file lacks {_first_line(exc)}; delete it to have "
                            "it rebuilt") from None
        expected = meta.pop("sha256", None)
        if expected is not None and expected != _checksum(arrays):
            raise DataError(f"{path}: basis file is corrupt (sha256 of its arrays does not "
                            "match its metadata); delete it to have it rebuilt")
        n = phi.shape[0] if phi.ndim == 2 else -1
        if lam.ndim != 1 or phi.ndim != 2 or phi.shape[1] != lam.shape[0] or n < 1:
            raise DataError(f"{path}: basis arrays have inconsistent shapes "
                            f"(eigenvalues {lam.shape}, eigenvectors {phi.shape})")
        if "mass" in arrays:
            mass = sp.diags(arrays["mass"]).tocsr()
        else:
            mass = sp.csr_matrix((arrays["mass_data"], arrays["mass_indices"],
                                  arrays["mass_indptr"]), shape=(n, n))
        if mass.shape != (n, n) or not (np.isfinite(lam).all() and np.isfinite(phi).all()
                                        and np.isfinite(mass.data).all()):
            raise DataError(f"{path}: basis arrays are not finite or the mass has the wrong "
                            "shape; delete it to have it rebuilt")
        solver, seconds = meta.pop("solver", ""), float(meta.pop("seconds", 0.0))
        return cls(lam, phi, mass, residual, solver, seconds, meta)


def _checksum(arrays: dict[str, np.ndarray]) -> str:
    digest = hashlib.sha256()
    for name in sorted(arrays):
        a = np.ascontiguousarray(arrays[name])
        digest.update(f"{name}:{a.dtype.str}:{a.shape}".encode())
        digest.update(memoryview(a))  # the same bytes as a.tobytes(), without the copy
    return digest.hexdigest()


def _first_line(exc: BaseException) -> str:
    text = str(exc).strip().splitlines()
    return text[0] if text else type(exc).__name__
