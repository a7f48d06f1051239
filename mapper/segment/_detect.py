"""The `detect` backend: a closed-vocabulary ONNX box detector (YOLOX, YOLOv5, YOLOv8 output layouts), then a mask
per box from SAM (ONNX, when configured) or from the weight-free depth segmenter (`_boxseg`).

Pre-processing (letterbox): r = min(S / H, S / W); the image is resized (bilinear) to (round(H r), round(W r)) and
padded with grey 114 to S x S. YOLOX pads bottom/right and feeds BGR 0..255; the YOLOv5/v8 (ultralytics) exports pad
both sides equally and feed RGB / 255.

Output layouts (S = the model's input side; strides 8, 16, 32 give the grids (S/8)^2 + (S/16)^2 + (S/32)^2 = G):
  yolox   (1, G, 5 + C) raw head outputs, grid cells row-major (y then x), stride 8 first: (dx, dy, log w, log h,
          objectness, C class scores); xy = (d + cell) * stride, wh = exp(log wh) * stride (input pixels);
          objectness and class scores are already sigmoids; score = objectness * class score.
  yolov5  (1, 3 G, 5 + C) decoded boxes (cx, cy, w, h input pixels), objectness, class scores.
  yolov8  (1, 4 + C, N) decoded boxes (cx, cy, w, h input pixels), class scores (no objectness).
"auto" picks by shape: N = G -> yolox, N = 3 G -> yolov5, channels-first (4 + C, N) -> yolov8.

Input-pixel coordinates have 0 at the left edge of the letterboxed input; an image box edge is (x - pad) / r, and in
the pixel-centre convention of `_types` x_img = (x - pad) / r - 0.5, clipped to the image.

Class names: COCO's 80 by default (the order YOLOX/YOLOv5/v8 COCO exports use), each with readable synonyms (LVIS
v1 synonyms, CC BY 4.0, plus a few added here: television, table, fridge), so "sofa" finds `couch`. A configured
class list writes "name|synonym|synonym". Prompts (query text) are matched to classes by `LabelMatcher` (exact name
or synonym, head noun, then the text embedder), and only the matched classes are scored.
"""
from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .._model_errors import ModelConfigError, ModelRuntimeError, ModelSignatureError
from .._onnx import TensorSpec, open_onnx
from ._annotations import LabelMatcher
from ._boxseg import BoxSegOptions, depth_box_mask
from ._ops import batched_nms, nms, resize_rgb
from ._registry import SegmenterBackend, model_path, register_segmenter
from ._types import Detection, box_mask, check_prompts, check_rgb, normalize_label

ROLE = "box detector"
INPUTS = {"image": TensorSpec(("images", "image", "input", "pixel_values", "input_0"), rank=4)}
OUTPUTS = {"out": TensorSpec(("output", "output0", "outputs", "predictions"), rank=3)}
STRIDES = (8, 16, 32)
LAYOUTS = ("auto", "yolox", "yolov5", "yolov8")
MASKS = ("auto", "sam", "depth", "box")

COCO_SYNONYMS: dict[str, tuple[str, ...]] = {
    "person": ('human', 'people'),
    "bicycle": ('bike',),
    "car": ('auto', 'automobile'),
    "motorcycle": (),
    "airplane": ('aeroplane',),
    "bus": ('autobus', 'charabanc', 'double-decker', 'motorbus', 'motorcoach'),
    "train": ('railroad train',),
    "truck": (),
    "boat": ('ship',),
    "traffic light": (),
    "fire hydrant": ('fireplug', 'hydrant'),
    "stop sign": (),
    "parking meter": (),
    "bench": (),
    "bird": (),
    "cat": (),
    "dog": (),
    "horse": (),
    "sheep": (),
    "cow": (),
    "elephant": (),
    "bear": (),
    "zebra": (),
    "giraffe": (),
    "backpack": ('knapsack', 'packsack', 'rucksack', 'haversack'),
    "umbrella": (),
    "handbag": ('purse', 'pocketbook'),
    "tie": ('necktie',),
    "suitcase": ('baggage', 'luggage'),
    "frisbee": (),
    "skis": ('ski',),
    "snowboard": (),
    "sports ball": ('ball',),
    "kite": (),
    "baseball bat": (),
    "baseball glove": ('baseball mitt',),
    "skateboard": (),
    "surfboard": (),
    "tennis racket": (),
    "bottle": (),
    "wine glass": ('wineglass',),
    "cup": (),
    "fork": (),
    "knife": (),
    "spoon": (),
    "bowl": (),
    "banana": (),
    "apple": (),
    "sandwich": (),
    "orange": (),
    "broccoli": (),
    "carrot": (),
    "hot dog": ('hotdog',),
    "pizza": (),
    "donut": ('doughnut',),
    "cake": (),
    "chair": (),
    "couch": ('sofa', 'lounge'),
    "potted plant": ('houseplant', 'plant', 'pot plant'),
    "bed": (),
    "dining table": ('table',),
    "toilet": (),
    "tv": ('television', 'television set', 'tv set'),
    "laptop": ('laptop computer', 'notebook computer'),
    "mouse": ('computer mouse',),
    "remote": ('remote control',),
    "keyboard": ('computer keyboard',),
    "cell phone": ('cellular telephone', 'cellular phone', 'cellphone', 'mobile phone', 'smart phone'),
    "microwave": ('microwave oven',),
    "oven": (),
    "toaster": (),
    "sink": (),
    "refrigerator": ('fridge',),
    "book": (),
    "clock": ('timepiece', 'timekeeper'),
    "vase": (),
    "scissors": (),
    "teddy bear": (),
    "hair drier": ('hair dryer',),
    "toothbrush": (),
}
COCO_CLASSES: tuple[str, ...] = tuple(COCO_SYNONYMS)


def parse_classes(entries: Sequence[str]) -> tuple[tuple[str, ...], dict[str, tuple[str, ...]]]:
    """["couch|sofa", "chair"] -> (("couch", "chair"), {"couch": ("sofa",), "chair": ()}); empty: COCO's 80."""
    if not entries:
        return COCO_CLASSES, dict(COCO_SYNONYMS)
    names: list[str] = []
    synonyms: dict[str, tuple[str, ...]] = {}
    for i, entry in enumerate(entries):
        parts = [normalize_label(p) for p in str(entry).split("|")]
        parts = [p for p in parts if p]
        if not parts:
            raise ModelConfigError("[segment.detect] classes", f"entry {i} ({entry!r}) names no class")
        names.append(parts[0])
        synonyms[parts[0]] = tuple(dict.fromkeys(p for p in parts[1:] if p != parts[0]))
    return tuple(names), synonyms


# -- pre-processing -------------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Letterbox:
    """How an (H, W) image sits in the S x S input: scale r, left/top padding (input px), resized size."""

    scale: float
    pad_x: float
    pad_y: float
    new_w: int
    new_h: int


def letterbox(rgb: np.ndarray, size: int, *, centred: bool) -> tuple[np.ndarray, Letterbox]:
    """(H, W, 3) uint8 -> (S, S, 3) uint8 RGB letterboxed with grey 114, and where the image went."""
    h, w = rgb.shape[:2]
    r = min(size / h, size / w)
    nh, nw = max(1, int(round(h * r))), max(1, int(round(w * r)))
    out = np.full((size, size, 3), 114, np.uint8)
    py = (size - nh) // 2 if centred else 0
    px = (size - nw) // 2 if centred else 0
    out[py:py + nh, px:px + nw] = resize_rgb(rgb, nh, nw)
    return out, Letterbox(r, float(px), float(py), nw, nh)


# -- output decoding ------------------------------------------------------------------------------------------------

def grid_cells(size: int, strides: Sequence[int] = STRIDES) -> tuple[np.ndarray, np.ndarray]:
    """(G, 2) float32 cell (x, y) and (G,) float32 stride, stride 8 first, each grid row-major (y then x)."""
    cells, steps = [], []
    for s in strides:
        n = size // s
        yy, xx = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
        cells.append(np.stack([xx.ravel(), yy.ravel()], 1))
        steps.append(np.full(n * n, s))
    return np.concatenate(cells).astype(np.float32), np.concatenate(steps).astype(np.float32)


def decode_yolox(raw: np.ndarray, size: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """raw: (G, 5 + C) YOLOX head output -> boxes (G, 4) cx, cy, w, h input px; objectness (G,); classes (G, C)."""
    raw = np.asarray(raw, np.float32)
    cells, steps = grid_cells(size)
    if raw.shape[0] != cells.shape[0]:
        raise ModelRuntimeError(f"YOLOX output has {raw.shape[0]} rows, expected {cells.shape[0]} for a {size} input")
    xy = (raw[:, :2] + cells) * steps[:, None]
    wh = np.exp(np.minimum(raw[:, 2:4], 20.0)) * steps[:, None]     # no overflow from a wild logit
    return np.concatenate([xy, wh], 1), raw[:, 4], raw[:, 5:]


def decode_yolox_reference(raw: np.ndarray, size: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The README's decode one anchor point at a time: walk strides 8, 16, 32, rows y, columns x."""
    raw = np.asarray(raw, np.float64)
    boxes = []
    i = 0
    for s in STRIDES:
        n = size // s
        for y in range(n):
            for x in range(n):
                dx, dy, lw, lh = raw[i, :4]
                boxes.append([(dx + x) * s, (dy + y) * s, np.exp(min(lw, 20.0)) * s, np.exp(min(lh, 20.0)) * s])
                i += 1
    return np.asarray(boxes, np.float32), raw[:, 4].astype(np.float32), raw[:, 5:].astype(np.float32)


def split_output(out: np.ndarray, layout: str, size: int, num_classes: int
                 ) -> tuple[str, np.ndarray, np.ndarray | None, np.ndarray]:
    """A (1, ., .) detector output -> (layout, boxes (N, 4) cx cy w h input px, objectness (N,) or None,
    class scores (N, C)). `layout` "auto" is resolved by shape (module doc)."""
    out = np.asarray(out)
    if out.ndim != 3 or out.shape[0] != 1:
        raise ModelRuntimeError(f"detector output has shape {out.shape}, expected (1, N, 5 + C) or (1, 4 + C, N)")
    g = sum((size // s) ** 2 for s in STRIDES)
    a, b = out.shape[1:]
    if layout == "auto":
        if b == 5 + num_classes and a == g:
            layout = "yolox"
        elif b == 5 + num_classes and a == 3 * g:
            layout = "yolov5"
        elif a == 4 + num_classes:
            layout = "yolov8"
        else:
            raise ModelRuntimeError(f"detector output {out.shape} fits no layout for {num_classes} classes and a "
                                    f"{size} input (yolox (1, {g}, {5 + num_classes}), yolov5 (1, {3 * g}, "
                                    f"{5 + num_classes}), yolov8 (1, {4 + num_classes}, N)); set layout and classes")
    want = {"yolox": (None, 5 + num_classes), "yolov5": (None, 5 + num_classes), "yolov8": (4 + num_classes, None)}
    ra, rb = want[layout]
    if (ra is not None and a != ra) or (rb is not None and b != rb):
        raise ModelRuntimeError(f"detector output {out.shape} does not fit layout {layout} with {num_classes} "
                                "classes")
    if layout == "yolox":
        boxes, obj, cls = decode_yolox(out[0], size)
        return layout, boxes, obj, cls
    if layout == "yolov5":
        m = np.asarray(out[0], np.float32)
        return layout, m[:, :4], m[:, 4], m[:, 5:]
    m = np.asarray(out[0], np.float32).T
    return layout, m[:, :4], None, m[:, 4:]


def to_image_boxes(cxcywh: np.ndarray, lb: Letterbox, height: int, width: int) -> np.ndarray:
    """(N, 4) cx, cy, w, h in input px -> (N, 4) float32 xyxy image px, pixel-centre convention, clipped."""
    b = np.asarray(cxcywh, np.float64)
    x0 = (b[:, 0] - b[:, 2] / 2 - lb.pad_x) / lb.scale - 0.5
    y0 = (b[:, 1] - b[:, 3] / 2 - lb.pad_y) / lb.scale - 0.5
    x1 = (b[:, 0] + b[:, 2] / 2 - lb.pad_x) / lb.scale - 0.5
    y1 = (b[:, 1] + b[:, 3] / 2 - lb.pad_y) / lb.scale - 0.5
    return np.stack([np.clip(x0, -0.5, width - 0.5), np.clip(y0, -0.5, height - 0.5),
                     np.clip(x1, -0.5, width - 0.5), np.clip(y1, -0.5, height - 0.5)], 1).astype(np.float32)


@dataclass(frozen=True, eq=False)
class ClassBoxes:
    """Detector output after the score threshold and class-wise NMS: boxes (K, 4) float32 xyxy image px
    (pixel-centre convention), scores (K,), class_ids (K,) int64 into the detector's class list; best first."""

    boxes: np.ndarray
    scores: np.ndarray
    class_ids: np.ndarray


class OnnxBoxDetector:
    """detect(rgb, class_ids=None) -> ClassBoxes. class_ids restricts scoring to those classes (the rest are never
    a box's class); score = objectness * class score (yolox, yolov5) or the class score (yolov8)."""

    def __init__(self, model_path: str | Path, *, classes: Sequence[str] = COCO_CLASSES, layout: str = "auto",
                 device: str = "cpu", input_size: int = 0, score_threshold: float = 0.25, nms_iou: float = 0.45,
                 agnostic_nms: bool = False, max_detections: int = 100) -> None:
        if layout not in LAYOUTS:
            raise ModelConfigError("[segment.detect] layout", f"{layout!r}; expected one of {list(LAYOUTS)}")
        self.model = open_onnx(model_path, role=ROLE, device=device, inputs=INPUTS, outputs=OUTPUTS)
        dims = self.model.fixed_dims("image")
        if dims[1] not in (None, 3) or (dims[2] and dims[3] and dims[2] != dims[3]):
            raise ModelSignatureError(ROLE, model_path, kind="image input shape", expected=["(1, 3, S, S)"],
                                      found=[str(self.model.input_shapes[self.model.inputs["image"]])])
        size = dims[2] or dims[3] or input_size
        if not size:
            raise ModelConfigError("[segment.detect] input_size", f"{model_path} has a dynamic input size; set "
                                   "input_size (e.g. 416 or 640)")
        if input_size and dims[2] and input_size != dims[2]:
            raise ModelConfigError("[segment.detect] input_size", f"{input_size}, but {model_path} takes {dims[2]}")
        self.size = int(size)
        self.classes = tuple(classes)
        self.layout = layout
        self.score_threshold = float(score_threshold)
        self.nms_iou = float(nms_iou)
        self.agnostic_nms = bool(agnostic_nms)
        self.max_detections = int(max_detections)
        if layout == "auto":
            shape = self.model.session.get_outputs()[0].shape
            if shape and all(isinstance(d, int) and d > 0 for d in shape):
                try:
                    self.layout = split_output(np.zeros(shape, np.float32), "auto", self.size, len(self.classes))[0]
                except ModelRuntimeError as exc:
                    raise ModelSignatureError(ROLE, model_path, kind="output shape", expected=[
                        "yolox / yolov5 (1, N, 5 + C)", "yolov8 (1, 4 + C, N)"], found=[str(list(shape))],
                        detail=f"{exc}") from None

    def preprocess(self, rgb: np.ndarray) -> tuple[np.ndarray, Letterbox]:
        """(H, W, 3) uint8 RGB -> (1, 3, S, S) float32 in the model's convention (module doc)."""
        yolox = self.layout in ("auto", "yolox")
        boxed, lb = letterbox(rgb, self.size, centred=not yolox)
        if yolox:
            x = boxed[..., ::-1].astype(np.float32)
        else:
            x = boxed.astype(np.float32) / 255.0
        return np.ascontiguousarray(x.transpose(2, 0, 1)[None]), lb

    def detect(self, rgb: np.ndarray, class_ids: Sequence[int] | None = None) -> ClassBoxes:
        height, width = rgb.shape[:2]
        x, lb = self.preprocess(rgb)
        try:
            (out,) = self.model.run({"image": x}, ("out",))
        except Exception as exc:
            raise ModelRuntimeError(f"{ROLE} {self.model.path} failed on {x.shape}: {exc}") from exc
        layout, cxcywh, obj, cls = split_output(out, self.layout, self.size, len(self.classes))
        if self.layout == "auto" and layout != "yolox":
            # The input convention follows the layout: pre-process again the ultralytics way.
            self.layout = layout
            return self.detect(rgb, class_ids)
        allowed = np.arange(cls.shape[1]) if class_ids is None else np.asarray(sorted(set(class_ids)), np.int64)
        if allowed.size == 0:
            return ClassBoxes(np.zeros((0, 4), np.float32), np.zeros(0, np.float32), np.zeros(0, np.int64))
        sub = cls[:, allowed]
        best = np.argmax(sub, axis=1)
        score = sub[np.arange(len(sub)), best] * (obj if obj is not None else 1.0)
        keep = np.flatnonzero(score >= self.score_threshold)
        boxes = to_image_boxes(cxcywh[keep], lb, height, width)
        scores = score[keep].astype(np.float32)
        ids = allowed[best[keep]]
        ok = (boxes[:, 2] > boxes[:, 0]) & (boxes[:, 3] > boxes[:, 1])
        boxes, scores, ids = boxes[ok], scores[ok], ids[ok]
        order = (nms(boxes, scores, self.nms_iou) if self.agnostic_nms
                 else batched_nms(boxes, scores, ids, self.nms_iou))[: self.max_detections]
        return ClassBoxes(boxes[order], scores[order], ids[order])


# -- the backend ------------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class DetectConfig:
    """[segment.detect]. model: the ONNX file (relative: against the config file's folder); classes: the model's
    class names in output order, "name|synonym|..." (empty: COCO's 80 with synonyms); layout: auto | yolox | yolov5
    | yolov8; input_size: only for a dynamic-size export; mask: auto (sam when sam_encoder/sam_decoder are set, else
    depth) | sam | depth | box; depth_*: the weight-free segmenter's options (mapper.segment._boxseg);
    match_threshold: how close (cosine) a prompt must be to a class name or synonym to select it."""

    model: str | None = None
    classes: tuple[str, ...] = ()
    layout: str = "auto"
    input_size: int = 0
    score_threshold: float = 0.25
    nms_iou: float = 0.45
    agnostic_nms: bool = False
    max_detections: int = 100
    min_pixels: int = 20
    mask: str = "auto"
    sam_encoder: str | None = None
    sam_decoder: str | None = None
    sam_image_size: int = 1024
    depth_gap_m: float = 0.02
    depth_gap_rel: float = 0.05          # the defaults bench_segment chose on its tuning split (office)
    depth_colour_gap: float = 30.0
    match_threshold: float = 0.55


class DetectSegmenter:
    """segment(rgb, depth_m=..., prompts=None) -> a Detection per detector box of any class; with prompts, only
    the classes the prompts match (module doc) are scored. Detection.label is the class name, mask from SAM, the
    depth segmenter (without depth in the call: the box) or the box, per `mask`."""

    name = "detect"
    closed_vocabulary = True      # queryd passes the matched classes as prompts
    full_resolution = True        # the build segments keyframes on the log's own frames (mapper._semantic)

    def __init__(self, *, detector: OnnxBoxDetector, synonyms: Mapping[str, Sequence[str]] | None = None,
                 embedder=None, sam=None, mask: str = "auto", depth_options: BoxSegOptions = BoxSegOptions(),
                 min_pixels: int = 20, match_threshold: float = 0.55) -> None:
        if mask not in MASKS:
            raise ModelConfigError("[segment.detect] mask", f"{mask!r}; expected one of {list(MASKS)}")
        if mask == "sam" and sam is None:
            raise ModelConfigError("[segment.detect] mask", "sam, but sam_encoder / sam_decoder are not set")
        self.detector = detector
        self.classes = detector.classes
        self.synonyms = {c: tuple((synonyms or {}).get(c, ())) for c in self.classes}
        self.sam = sam
        self.mask = ("sam" if sam is not None else "depth") if mask == "auto" else mask
        self.depth_options = depth_options
        self.min_pixels = int(min_pixels)
        self.matcher = LabelMatcher(embedder, match_threshold=match_threshold)
        self._text_class: dict[str, str] = {}
        for c in self.classes:
            for t in (c, *self.synonyms[c]):
                self._text_class.setdefault(t, c)

    def check(self) -> None:
        """Nothing external to reach; the model was validated when it was loaded."""

    def class_texts(self, label: str) -> tuple[str, ...]:
        """The class name and its synonyms: the texts a map embeds for this class (their mean), so a query for a
        synonym finds it."""
        return (label, *self.synonyms.get(label, ()))

    def match_classes(self, prompts: Sequence[str]) -> list[int]:
        """Indices of the classes whose name or a synonym matches a prompt (LabelMatcher's rule)."""
        texts = list(self._text_class)
        ids: dict[int, None] = {}
        for p in prompts:
            for t in self.matcher.match(p, texts).labels:
                ids.setdefault(self.classes.index(self._text_class[t]), None)
        return list(ids)

    def segment(self, rgb: np.ndarray, *, depth_m: np.ndarray | None = None, prompts: Sequence[str] | None = None,
                instances: np.ndarray | None = None, labels: Mapping[int, str] | None = None) -> list[Detection]:
        rgb = check_rgb(rgb)
        prompts = check_prompts(prompts)
        class_ids = None
        if prompts is not None:
            class_ids = self.match_classes(prompts)
            if not class_ids:
                return []
        found = self.detector.detect(rgb, class_ids)
        height, width = rgb.shape[:2]
        if len(found.scores) == 0:
            return []
        if self.mask == "sam":
            masks, _ = self.sam.masks(rgb, found.boxes)
        elif self.mask == "depth" and depth_m is not None:
            masks = np.stack([depth_box_mask(depth_m, b, rgb=rgb, options=self.depth_options) for b in found.boxes])
        else:
            masks = np.stack([box_mask(b, height, width) for b in found.boxes])
        out = []
        for k in range(len(found.scores)):
            if np.count_nonzero(masks[k]) < self.min_pixels:
                continue
            out.append(Detection(label=self.classes[int(found.class_ids[k])], score=float(found.scores[k]),
                                 box_xyxy=found.boxes[k], mask=masks[k]))
        return out


def _make(cfg: DetectConfig, *, embedder=None, device: str = "cpu", base_dir: Path | None = None) -> DetectSegmenter:
    from ._sam import SamBoxSegmenter

    for key in ("score_threshold", "nms_iou"):
        v = getattr(cfg, key)
        if not 0.0 <= v <= 1.0:
            raise ModelConfigError(f"[segment.detect] {key}", f"must be in [0, 1], got {v}")
    if bool(cfg.sam_encoder) != bool(cfg.sam_decoder):
        raise ModelConfigError("[segment.detect] sam_encoder/sam_decoder", "give both or neither")
    if cfg.mask not in MASKS:
        raise ModelConfigError("[segment.detect] mask", f"{cfg.mask!r}; expected one of {list(MASKS)}")
    names, synonyms = parse_classes(cfg.classes)
    detector = OnnxBoxDetector(
        model_path(cfg.model, "model", backend="detect", base_dir=base_dir,
                   why="the detect segmenter needs an ONNX box detector, e.g. YOLOX-Nano"),
        classes=names, layout=cfg.layout, device=device, input_size=cfg.input_size,
        score_threshold=cfg.score_threshold, nms_iou=cfg.nms_iou, agnostic_nms=cfg.agnostic_nms,
        max_detections=cfg.max_detections)
    sam = None
    if cfg.sam_encoder and cfg.mask in ("auto", "sam"):
        sam = SamBoxSegmenter(model_path(cfg.sam_encoder, "sam_encoder", backend="detect", base_dir=base_dir, why=""),
                              model_path(cfg.sam_decoder, "sam_decoder", backend="detect", base_dir=base_dir, why=""),
                              device=device, image_size=cfg.sam_image_size)
    options = BoxSegOptions(gap_m=cfg.depth_gap_m, gap_rel=cfg.depth_gap_rel, colour_gap=cfg.depth_colour_gap)
    return DetectSegmenter(detector=detector, synonyms=synonyms, embedder=embedder, sam=sam, mask=cfg.mask,
                           depth_options=options, min_pixels=cfg.min_pixels, match_threshold=cfg.match_threshold)


BACKEND = register_segmenter(SegmenterBackend(
    name="detect", config_type=DetectConfig, factory=_make, path_keys=("model", "sam_encoder", "sam_decoder"),
    summary="an ONNX box detector (YOLOX / YOLOv5 / YOLOv8, COCO classes by default) + SAM or depth masks"))
