"""`queryd eval`: the contract's query metrics (CONTRACT.md section 4) for Go-SLAM and the paper's two baselines.

- go-slam:   the daemon's query (embedding match, keyframe pruning, re-segmentation, Gaussian voting, expansion).
- baseline1: closed-set labels. Every map label is mapped to its nearest COCO-80 class by text embedding (labels
             whose best COCO similarity is below `COCO_MIN_SCORE` are lost), the query is mapped the same way, and the
             answer is every object of that COCO class.
- baseline2: the query compared directly with the labels: objects whose label equals the query or appears in it
             as whole words; no embedding match, no pruning, no re-segmentation.

Every go-slam miss is put down to one step: "text" when the class step went wrong (no class, "absent", or classes
none of whose objects is a target), "geometry" when a right class was matched but the boxes missed (a target not
found, or a box that hits nothing). A right class is one with an object whose label is a target's ground-truth
label or whose box overlaps a target's (IoU >= IOU_TP: a built map may name an object differently).
"""
from __future__ import annotations

import json
import re
from dataclasses import asdict, dataclass, field
from importlib import resources
from pathlib import Path

import numpy as np

from schemas import UserInputError

from ._errors import QuerydError

IOU_TP = 0.25
COCO_MIN_SCORE = 0.5
METHODS = ("go-slam", "baseline1", "baseline2")

COCO80 = (
    "person", "bicycle", "car", "motorcycle", "airplane", "bus", "train", "truck", "boat", "traffic light",
    "fire hydrant", "stop sign", "parking meter", "bench", "bird", "cat", "dog", "horse", "sheep", "cow", "elephant",
    "bear", "zebra", "giraffe", "backpack", "umbrella", "handbag", "tie", "suitcase", "frisbee", "skis", "snowboard",
    "sports ball", "kite", "baseball bat", "baseball glove", "skateboard", "surfboard", "tennis racket", "bottle",
    "wine glass", "cup", "fork", "knife", "spoon", "bowl", "banana", "apple", "sandwich", "orange", "broccoli",
    "carrot", "hot dog", "pizza", "donut", "cake", "chair", "couch", "potted plant", "bed", "dining table", "toilet",
    "tv", "laptop", "mouse", "remote", "keyboard", "cell phone", "microwave", "oven", "toaster", "sink",
    "refrigerator", "book", "clock", "vase", "scissors", "teddy bear", "hair drier", "toothbrush",
)


class EvalInputError(QuerydError, UserInputError):
    def __init__(self, what: str, problem: str) -> None:
        super().__init__(f"eval: {what}: {problem}")


@dataclass(frozen=True)
class Query:
    text: str
    targets: tuple[int, ...]          # ground-truth object ids


@dataclass(frozen=True)
class QueryScore:
    text: str
    targets: tuple[int, ...]
    returned: int
    true_positives: int
    precision: float
    recall: float
    iou: float
    matched_classes: tuple[str, ...] = ()
    class_match: str = ""            # matched | absent | unknown (go-slam only)
    error: str = ""                  # "" (all found, nothing wrong) | text | geometry (go-slam only)


@dataclass
class MethodScore:
    method: str
    precision: float
    recall: float
    iou: float
    queries: list[QueryScore] = field(default_factory=list)
    text_errors: int = 0              # go-slam: queries lost at the class step
    geometry_errors: int = 0          # go-slam: right class, wrong or missing boxes


# -- metrics --------------------------------------------------------------------------------------------------------
def box_iou(a_min, a_max, b_min, b_max) -> float:
    """Axis-aligned 3D IoU of two boxes (metres)."""
    a_min, a_max, b_min, b_max = (np.asarray(v, float) for v in (a_min, a_max, b_min, b_max))
    inter = np.prod(np.clip(np.minimum(a_max, b_max) - np.maximum(a_min, b_min), 0, None))
    vol_a = np.prod(np.clip(a_max - a_min, 0, None))
    vol_b = np.prod(np.clip(b_max - b_min, 0, None))
    union = vol_a + vol_b - inter
    return float(inter / union) if union > 0 else 0.0


def score_query(returned: list[tuple[np.ndarray, np.ndarray]], targets: list[tuple[np.ndarray, np.ndarray]]):
    """(true positives, precision, recall, mean best IoU) per the contract: greedy, highest IoU first, IoU >= 0.25."""
    ious = np.array([[box_iou(r[0], r[1], t[0], t[1]) for t in targets] for r in returned]).reshape(
        len(returned), len(targets))
    tp = 0
    used_r, used_t = set(), set()
    for flat in np.argsort(-ious, axis=None, kind="stable"):
        i, j = divmod(int(flat), len(targets))
        if ious[i, j] < IOU_TP:
            break
        if i in used_r or j in used_t:
            continue
        used_r.add(i)
        used_t.add(j)
        tp += 1
    precision = tp / len(returned) if returned else 0.0
    recall = tp / len(targets) if targets else 0.0
    iou = float(ious.max(axis=0).mean()) if returned and targets else 0.0
    return tp, precision, recall, iou


# -- query sets -----------------------------------------------------------------------------------------------------
def default_query_file(scene: str) -> Path | None:
    """The bundled 10-query set of a simulated scene (queryd/queries/<scene>.json), if there is one."""
    p = resources.files("queryd").joinpath(f"queries/{scene}.json")
    return Path(str(p)) if p.is_file() else None


def load_queries(path: Path | None, gt: list) -> list[Query]:
    """Queries from a file (`targets` as GT ids, or `target_labels` resolved against the ground truth), else one
    query per distinct ground-truth label (the contract's default)."""
    by_label: dict[str, list[int]] = {}
    for o in gt:
        by_label.setdefault(o.label, []).append(int(o.id))
    if path is None:
        return [Query(label, tuple(ids)) for label, ids in sorted(by_label.items())]
    try:
        raw = json.loads(Path(path).read_text())
    except (OSError, ValueError) as exc:
        raise EvalInputError(str(path), f"cannot read queries ({exc})") from None
    if not isinstance(raw, list):
        raise EvalInputError(str(path), 'must be a JSON list of {"text": ..., "targets": [ids]}')
    gt_ids = {int(o.id) for o in gt}
    out = []
    for i, q in enumerate(raw):
        if not isinstance(q, dict) or not isinstance(q.get("text"), str):
            raise EvalInputError(str(path), f"entry {i} needs a string 'text'")
        if "targets" in q:
            targets = [int(t) for t in q["targets"]]
            unknown = sorted(set(targets) - gt_ids)
            if unknown:
                raise EvalInputError(str(path), f"entry {i} ('{q['text']}') names unknown ground-truth ids {unknown}")
        elif "target_labels" in q:
            targets = [t for lab in q["target_labels"] for t in by_label.get(lab, [])]
        else:
            raise EvalInputError(str(path), f"entry {i} ('{q['text']}') needs 'targets' or 'target_labels'")
        if targets:
            out.append(Query(q["text"], tuple(targets)))
    return out


# -- the methods ----------------------------------------------------------------------------------------------------
def _norm(text: str) -> str:
    return " ".join(re.findall(r"[a-z0-9]+", text.lower()))


def baseline2_boxes(objects, text: str):
    q = f" {_norm(text)} "
    return [(np.asarray(o.bbox_min), np.asarray(o.bbox_max)) for o in objects
            if _norm(o.label) and f" {_norm(o.label)} " in q]


class ClosedSet:
    """Baseline 1: labels snapped to COCO-80 by embedding similarity."""

    def __init__(self, embedder, labels: list[str]) -> None:
        self.embedder = embedder
        self._coco = embedder.embed(list(COCO80))
        self.label_to_coco = {}
        if labels:
            sims = embedder.embed(labels) @ self._coco.T
            for lab, row in zip(labels, sims):
                j = int(np.argmax(row))
                self.label_to_coco[lab] = COCO80[j] if row[j] >= COCO_MIN_SCORE else None

    def boxes(self, objects, text: str):
        row = self.embedder.embed([text])[0] @ self._coco.T
        coco = COCO80[int(np.argmax(row))]
        return [(np.asarray(o.bbox_min), np.asarray(o.bbox_max)) for o in objects
                if self.label_to_coco.get(o.label) == coco]


def evaluate(map_dir: Path, log: Path, *, queries_file: Path | None = None, engine=None) -> dict:
    """Scores of every method on one map; returns a JSON-ready dict."""
    from mapper.ingest import LogReader

    gt = LogReader(log).ground_truth_objects()
    if not gt:
        raise EvalInputError(str(log), "has no /groundtruth/objects")
    queries = load_queries(queries_file, gt)
    gt_box = {int(o.id): (np.asarray(o.min, float), np.asarray(o.max, float)) for o in gt}
    if engine is None:
        from ._engine import QueryEngine

        engine = QueryEngine.from_map_dir(map_dir, plan=False)
    objects = engine.map.objects
    closed = ClosedSet(engine.embedder, sorted({o.label for o in objects}))
    gt_label = {int(o.id): o.label for o in gt}
    last: dict = {}

    def go_slam(text: str):
        loc = engine.localize(text, max_results=20)
        last["loc"] = loc
        return [(h.bbox_min, h.bbox_max) for h in loc.objects]

    methods = {
        "go-slam": go_slam,
        "baseline1": lambda text: closed.boxes(objects, text),
        "baseline2": lambda text: baseline2_boxes(objects, text),
    }
    results = {}
    for name, fn in methods.items():
        scores = []
        for q in queries:
            returned = fn(q.text)
            targets = [gt_box[t] for t in q.targets]
            tp, p, r, iou = score_query(returned, targets)
            extra = {}
            if name == "go-slam":
                loc = last["loc"]
                classes = tuple(loc.classes)
                extra = {"matched_classes": classes, "class_match": loc.verdict,
                         "error": blame(classes, q.targets, objects, gt_label, gt_box, tp=tp, returned=len(returned))}
            scores.append(QueryScore(q.text, q.targets, len(returned), tp, p, r, iou, **extra))
        results[name] = MethodScore(name, float(np.mean([s.precision for s in scores])) if scores else 0.0,
                                    float(np.mean([s.recall for s in scores])) if scores else 0.0,
                                    float(np.mean([s.iou for s in scores])) if scores else 0.0, scores,
                                    sum(s.error == "text" for s in scores), sum(s.error == "geometry" for s in scores))
    return {"map": str(map_dir), "log": str(log), "queries": [asdict(q) for q in queries],
            "methods": {k: asdict(v) for k, v in results.items()}}


def blame(classes: tuple[str, ...], targets: tuple[int, ...], objects, gt_label: dict[int, str],
          gt_box: dict[int, tuple[np.ndarray, np.ndarray]], *, tp: int, returned: int) -> str:
    """Which step lost a query: "" (every target found and every box a hit), "text" or "geometry" (module doc)."""
    if tp == len(targets) and returned == tp:
        return ""
    wanted = {gt_label.get(t) for t in targets}
    right = False
    for o in objects:
        if o.label not in classes:
            continue
        if o.label in wanted or any(box_iou(o.bbox_min, o.bbox_max, *gt_box[t]) >= IOU_TP for t in targets):
            right = True
            break
    return "geometry" if right else "text"


def format_table(scene_results: dict[str, dict]) -> str:
    """Table I of the paper: precision / recall / IoU per scene and method."""
    scenes = list(scene_results)
    head = "| method | " + " | ".join(f"{s} P | {s} R | {s} IoU" for s in scenes) + " |"
    sep = "|---|" + "---|---|---|" * len(scenes)
    rows = [head, sep]
    for m in METHODS:
        cells = []
        for s in scenes:
            r = scene_results[s]["methods"][m]
            cells += [f"{r['precision']:.2f}", f"{r['recall']:.2f}", f"{r['iou']:.2f}"]
        rows.append(f"| {m} | " + " | ".join(cells) + " |")
    return "\n".join(rows)


def format_go_slam_queries(result: dict) -> str:
    """The go-slam misses split by step, then one line per query with the classes it matched."""
    gs = result["methods"]["go-slam"]
    lines = [f"go-slam misses: {gs.get('text_errors', 0)} at the text step (wrong or no class), "
             f"{gs.get('geometry_errors', 0)} at the geometry step (right class, bad or missing box)"]
    for q in gs["queries"]:
        classes = ", ".join(q.get("matched_classes") or ()) or q.get("class_match") or "-"
        lines.append(f"  {q['text']!r:28} targets={len(q['targets'])} returned={q['returned']} "
                     f"P={q['precision']:.2f} R={q['recall']:.2f} IoU={q['iou']:.2f} class={classes}"
                     + (f"  <- {q['error']} error" if q.get("error") else ""))
    return "\n".join(lines)
