"""The annotations backend: detections straight from simulator instance masks and their labels.

Prompt matching rule (prompts=[text, ...]); each prompt is matched on its own and the results are united:

1. Normalise the prompt and every *present* label (`normalize_label`: lower case, '_'/'-' -> space, no leading
   article or surrounding punctuation). A present label is one whose instance has at least `min_pixels` pixels.
2. Exact: if some present labels equal the normalised prompt, the match is exactly those labels ("office chair"
   finds "office chair" but not the plain "chair" beside it).
3. Otherwise semantic, with the text embedder (cosine = dot product of unit rows):
   s(l) = cos(prompt, l) for each distinct present label l; best b = argmax s.
   - if s(b) < match_threshold (default 0.55): no match, the prompt returns [];
   - else the match is b's family: every present label l with s(l) >= match_threshold and cos(l, b) >=
     family_threshold (default 0.80). "swivel chair" -> {"chair", "office chair"} (cos 0.87 to each other) but not
     "armchair" or "sofa"; "couch" -> {"sofa"}; a prompt near two unrelated labels keeps only the best one's family.
4. Head-noun back-off: when a prompt of several words matches nothing by rules 2-3, its head noun is matched
   instead (`head_noun`: the last word before a post-modifier such as "of", "with", "on", "next to"; English noun
   phrases put the head last). "throw pillow" -> "pillow" -> {"cushion"}; the full prompt always goes first, so
   "sports bag" still finds "sports bag" alone and not every bag.
5. Without an embedder only rules 2 and 4 (exact) apply.

The defaults are tuned for all-MiniLM-L6-v2, where unrelated object names score 0.3 - 0.5 and paraphrases of the
same object 0.55 - 1.0; another embedder may need other thresholds (config keys `match_threshold`,
`family_threshold`).
"""
from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from ..embed import TextEmbedder
from ._registry import SegmenterBackend, register_segmenter
from ._types import (Detection, SegmentInputError, box_from_mask, check_prompts, check_rgb, normalize_label)


@dataclass(frozen=True)
class LabelMatch:
    """The outcome of matching one prompt against present labels.

    labels: the matched present labels (original spelling), best first; rule: "exact", "semantic" or "none", the
    first two followed by " (head noun 'X')" when the head-noun back-off matched;
    best_score: cos(prompt, best label) (1.0 for exact, nan when no embedder was consulted); scores: label -> cos.
    """

    prompt: str
    labels: tuple[str, ...]
    rule: str
    best_score: float
    scores: Mapping[str, float]


class LabelMatcher:
    """Applies the module's matching rule; caches label embeddings (labels repeat on every frame)."""

    def __init__(self, embedder: TextEmbedder | None, *, match_threshold: float = 0.55,
                 family_threshold: float = 0.80) -> None:
        self.embedder = embedder
        self.match_threshold = float(match_threshold)
        self.family_threshold = float(family_threshold)
        self._cache: dict[str, np.ndarray] = {}

    def _vectors(self, texts: Sequence[str]) -> np.ndarray:
        missing = [t for t in dict.fromkeys(texts) if t not in self._cache]
        if missing:
            for t, v in zip(missing, self.embedder.embed(missing)):
                self._cache[t] = v
        return np.stack([self._cache[t] for t in texts])

    def match(self, prompt: str, labels: Sequence[str]) -> LabelMatch:
        full = self._match(prompt, labels)
        head = head_noun(prompt)
        if full.labels or head == normalize_label(prompt):
            return full
        backoff = self._match(head, labels)
        if not backoff.labels:
            return full
        return LabelMatch(prompt, backoff.labels, f"{backoff.rule} (head noun '{head}')", backoff.best_score,
                          backoff.scores)

    def _match(self, prompt: str, labels: Sequence[str]) -> LabelMatch:
        by_norm: dict[str, list[str]] = {}
        for label in dict.fromkeys(labels):
            by_norm.setdefault(normalize_label(label), []).append(label)
        by_norm.pop("", None)
        p = normalize_label(prompt)
        if p in by_norm:
            return LabelMatch(prompt, tuple(by_norm[p]), "exact", 1.0, {l: 1.0 for l in by_norm[p]})
        if self.embedder is None or not by_norm or not p:
            return LabelMatch(prompt, (), "none", float("nan"), {})
        norms = list(by_norm)
        vecs = self._vectors([p] + norms)
        s = vecs[1:] @ vecs[0]
        b = int(np.argmax(s))
        scores = {l: float(s[i]) for i, n in enumerate(norms) for l in by_norm[n]}
        if s[b] < self.match_threshold:
            return LabelMatch(prompt, (), "none", float(s[b]), scores)
        fam = vecs[1:] @ vecs[1 + b]
        members = [i for i in range(len(norms))
                   if i == b or (s[i] >= self.match_threshold and fam[i] >= self.family_threshold)]
        members.sort(key=lambda i: -s[i])
        return LabelMatch(prompt, tuple(l for i in members for l in by_norm[norms[i]]), "semantic", float(s[b]),
                          scores)


_POST_MODIFIER = re.compile(r"\s(?:of|with|for|on|in|at|near|from|by|under|next to|behind)\s")


def head_noun(text: str) -> str:
    """The head noun of an English noun phrase: "throw pillow" -> "pillow", "cup of coffee" -> "cup",
    "chair with wheels" -> "chair"; one word stays as it is. Normalised (`normalize_label`)."""
    t = normalize_label(text)
    t = _POST_MODIFIER.split(f" {t} ")[0].strip() or t
    return t.split()[-1] if t.split() else t


class AnnotationsSegmenter:
    """Detections from simulator instance masks: one per instance id present with >= min_pixels pixels.

    segment(rgb, instances=(H, W) uint16, labels={id: label}) -> Detection(label, score 1.0, box from the mask,
    mask, instance_id). An id missing from `labels` is labelled "object <id>". With prompts, only instances whose
    label matches a prompt (module doc) are returned; their label stays the annotation label.
    """

    name = "annotations"

    def __init__(self, *, embedder: TextEmbedder | None = None, min_pixels: int = 20, match_threshold: float = 0.55,
                 family_threshold: float = 0.80) -> None:
        if min_pixels < 1:
            raise SegmentInputError("min_pixels", f"must be >= 1, got {min_pixels}")
        self.min_pixels = int(min_pixels)
        self.matcher = LabelMatcher(embedder, match_threshold=match_threshold, family_threshold=family_threshold)

    def check(self) -> None:
        """Nothing external to reach; present so every backend can be checked the same way before a build."""

    def segment(self, rgb: np.ndarray, *, depth_m: np.ndarray | None = None, prompts: Sequence[str] | None = None,
                instances: np.ndarray | None = None, labels: Mapping[int, str] | None = None) -> list[Detection]:
        rgb = check_rgb(rgb)
        prompts = check_prompts(prompts)
        if instances is None:
            raise SegmentInputError("instances", "the annotations segmenter needs simulator instance masks "
                                    "(the log has no instance topic; use --segmenter grounded or none)")
        instances = np.asarray(instances)
        if instances.shape != rgb.shape[:2] or instances.dtype.kind not in "ui":
            raise SegmentInputError("instances", f"expected {rgb.shape[:2]} integer ids, got {instances.shape} "
                                    f"{instances.dtype}")
        labels = {int(k): str(v) for k, v in (labels or {}).items()}
        ids, counts = np.unique(instances, return_counts=True)
        present = [(int(i), labels.get(int(i), f"object {int(i)}")) for i, c in zip(ids, counts)
                   if i != 0 and c >= self.min_pixels]
        if prompts is not None:
            wanted: set[str] = set()
            for prompt in prompts:
                wanted.update(self.matcher.match(prompt, [l for _, l in present]).labels)
            present = [(i, l) for i, l in present if l in wanted]
        out = []
        for inst, label in present:
            mask = instances == inst
            out.append(Detection(label=label, score=1.0, box_xyxy=box_from_mask(mask), mask=mask, instance_id=inst))
        return out


@dataclass(frozen=True)
class AnnotationsConfig:
    """[segment.annotations]: see the module doc for the matching thresholds."""

    min_pixels: int = 20
    match_threshold: float = 0.55
    family_threshold: float = 0.80


def _make(cfg: AnnotationsConfig, *, embedder=None, device: str = "cpu", base_dir=None) -> AnnotationsSegmenter:
    return AnnotationsSegmenter(embedder=embedder, min_pixels=cfg.min_pixels, match_threshold=cfg.match_threshold,
                                family_threshold=cfg.family_threshold)


BACKEND = register_segmenter(SegmenterBackend(
    name="annotations", config_type=AnnotationsConfig, factory=_make, needs_instances=True,
    summary="the simulator's instance masks and labels"))
