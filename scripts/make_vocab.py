"""Derive the packaged vocabulary (mapper/vocab/data/) from ../shared/vocab: LVIS v1 categories + RAM tags.

    python scripts/make_vocab.py [--src ../shared/vocab] [--out mapper/vocab/data]

Writes, atomically:
- concepts.json.gz: one entry per concept: id ("lvis:<category id>" or "ram:<tag>"), name, surface forms (name and
  synonyms, normalised), the LVIS one-line definition, its genus (the head noun phrase of the definition, e.g.
  backpack -> "bag": the word a user says for the more general thing) and the WordNet synset. A RAM tag that is
  already an LVIS name or synonym is folded into that LVIS concept instead of becoming a second one.
- wordnet.json.gz: the WordNet 3.0 noun hierarchy (lemmas' senses, synsets' hypernyms, each concept's synset),
  which places query words the concepts lack (a kind of a present class, a broader word, a known absent thing).
- minilm.npz: all-MiniLM-L6-v2 vectors of every surface form and definition (int8 rows with a per-row scale), so a
  daemon does not spend ~35 s embedding the vocabulary at start; other embedders compute theirs once and cache them.
- PROVENANCE.md: sources, licences, and the sha256 of each input; WORDNET_LICENSE.md: WordNet 3.0's licence text.

LVIS annotations are CC BY 4.0, the Detic metadata file and the RAM tag list Apache-2.0 (see PROVENANCE.md).
"""
from __future__ import annotations

import argparse
import gzip
import hashlib
import json
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "scripts"))

from mapper.vocab._lexicon import genus_of, surface_forms  # noqa: E402
from mapstore import write_bytes_atomic  # noqa: E402


def _sha(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def build_concepts(src: Path) -> list[dict]:
    lvis = json.loads((src / "lvis_v1_categories.json").read_text())
    concepts: list[dict] = []
    by_form: dict[str, int] = {}
    for c in sorted(lvis, key=lambda c: c["id"]):
        # One LVIS entry carries two names in one string ('monitor_(computer_equipment) computer_monitor').
        raw = [c["name"]] + [s for s in c["synonyms"] if s != c["name"]]
        names: list[str] = []
        for r in raw:
            names += r.split(" ") if "_" in r and " " in r else [r]
        forms = surface_forms(names)
        entry = {"id": f"lvis:{c['id']}", "name": forms[0] if forms else c["name"], "forms": forms,
                 "def": c["def"].strip(), "synset": c["synset"], "freq": c["frequency"]}
        concepts.append(entry)
        for f in forms:
            by_form.setdefault(f, len(concepts) - 1)
    ram = [t.strip() for t in (src / "ram_tag_list.txt").read_text().splitlines() if t.strip()]
    for tag in ram:
        forms = surface_forms([tag])
        if not forms or any(f in by_form for f in forms):
            continue
        concepts.append({"id": f"ram:{forms[0]}", "name": forms[0], "forms": forms, "def": "", "synset": "",
                         "freq": ""})
        for f in forms:
            by_form.setdefault(f, len(concepts) - 1)
    known = set(by_form)
    for e in concepts:
        e["genus"] = genus_of(e["def"], known) if e["def"] else ""
    return concepts


# Kinds of a concept this many WordNet levels below it. (Ancestors further up were tried as hypernyms and dropped:
# they made "chicken" and "duck" find a map's "bird", no pair gained.)
KIND_DEPTH = 2


def add_wordnet(concepts: list[dict], net) -> dict:
    """Adds to each concept what WordNet 3.0 knows about its synset (an LVIS category's own; a RAM tag's first noun
    sense), keeping only names the vocabulary does not already have as a form:
      wn_syn   its synset's other lemmas (true synonyms: "telly" for tv)
      wn_kind  [name, depth] lemmas of its hyponyms up to KIND_DEPTH levels down ("divan", "settee" for sofa)
      wn_gen   lemmas of its direct hypernyms ("portable computer" for laptop): a query naming the general thing
    Returns counts for the log."""
    # An LVIS category's own names stay its own; a RAM-only tag's name may also be a WordNet kind of an LVIS
    # category ("lorry" is a tag and a kind of truck).
    by_form = {f for c in concepts if c["id"].startswith("lvis:") for f in c["forms"]}
    syn_of: dict[int, list[int]] = {}          # synset offset -> concept indices denoting it
    own: list = []
    for i, c in enumerate(concepts):
        s = net.by_name(c["synset"]) if c["synset"] else net.first_sense(c["name"])
        own.append(s)
        if s is not None:
            syn_of.setdefault(s.offset, []).append(i)
    counts = {"with_synset": sum(s is not None for s in own), "syn": 0, "kind": 0, "gen": 0}
    for i, (c, s) in enumerate(zip(concepts, own)):
        if s is None:
            continue
        fresh = lambda names: [n for n in dict.fromkeys(surface_forms(names)) if n not in by_form]  # noqa: E731
        c["wn_syn"] = fresh(s.lemmas)
        kinds: dict[str, int] = {}
        # Kinds of LVIS categories only: a RAM tag is often a broad word ("animal", "person") whose hyponyms
        # would claim thousands of names.
        for off, d in [] if not c["id"].startswith("lvis:") else sorted(net.descendants(s, depth=KIND_DEPTH).items(), key=lambda x: x[1]):
            if off in syn_of:      # a kind the vocabulary has as its own concept keeps its own name
                continue
            for n in fresh(net.synsets[off].lemmas):
                kinds.setdefault(n, d)
        c["wn_kind"] = [[n, d] for n, d in kinds.items()]
        c["wn_gen"] = fresh([l for h in s.hypernyms for l in net.synsets[h].lemmas])
        for k in ("syn", "kind", "gen"):
            counts[k] += len(c[f"wn_{k}"])
    return counts


def wordnet_graph(concepts: list[dict], net) -> dict:
    """The whole WordNet 3.0 noun hierarchy, compactly, for matching at query time (mapper/vocab/_wordnet.py):
      names    synset index -> its first lemma (what an answer names)
      hyper    synset index -> hypernym synset indices
      senses   lemma -> synset indices in WordNet's sense order (most frequent first)
      concept  concept id -> the synset it denotes (an LVIS category's own; a RAM tag's first noun sense)
      gloss    synset index -> its gloss's definition (the example sentences after it dropped), for synsets under
               'physical entity' only ("" for the others): a map holds things, and an abstract sense's gloss
               ("broadcasting visual images ...") would only pull a description away from the thing it describes
    A query word the vocabulary lacks ("monstera", "seagull") is placed through it: a kind of a present class, a
    more general word for one, or a known thing the map does not hold."""
    offsets = sorted(net.synsets)
    index = {o: i for i, o in enumerate(offsets)}
    concept = {}
    for c in concepts:
        s = net.by_name(c["synset"]) if c["synset"] else net.first_sense(c["name"])
        if s is not None:
            concept[c["id"]] = index[s.offset]
    physical = net.descendants(net.first_sense("physical entity"), depth=64)   # deeper than any chain in WordNet 3.0
    return {"format": "goslam-wordnet", "version": 2,
            "names": [net.synsets[o].lemmas[0] for o in offsets],
            "gloss": [gloss_definition(net.synsets[o].gloss) if o in physical else "" for o in offsets],
            "hyper": [[index[h] for h in net.synsets[o].hypernyms if h in index] for o in offsets],
            "senses": _lemma_senses(net, index),
            "concept": concept}


def gloss_definition(gloss: str) -> str:
    """The definition part of a WordNet gloss: before its first quoted example ('an upholstered seat for more than
    one person'; 'a kitchen appliance for brewing coffee automatically; "the coffee maker is on"' -> its first
    part); a leading domain label in parentheses ("(computer science) an output device ...") dropped."""
    head = re.split(r';?\s*"', gloss, maxsplit=1)[0]
    head = re.sub(r"^\([^)]*\)\s*", "", head.strip())
    return head.strip(" ;")


def _lemma_senses(net, index: dict[int, int]) -> dict[str, list[int]]:
    """lemma -> synset indices in sense order, keyed as queries are normalised ("hot-water bottle" ->
    "hot water bottle", "w.c." -> "w c"); lemmas that meet on one key keep both sense lists, first lemma first."""
    out: dict[str, list[int]] = {}
    for w, offs in sorted(net.senses.items()):
        key = " ".join(re.sub(r"[^a-z0-9 ]+", " ", w.lower().replace("'", "")).split())
        if key:
            lst = out.setdefault(key, [])
            lst += [index[o] for o in offs if o in index and index[o] not in lst]
    return out


def wordnet_license(root: Path) -> str:
    """The WordNet 3.0 licence as data.noun carries it (its header lines), to ship beside the data derived from it
    (the licence asks that it appear on all copies)."""
    lines = []
    for line in (root / "data.noun").read_text(encoding="latin-1").splitlines():
        if not line.startswith("  "):
            break
        lines.append(line.strip().split(" ", 1)[1].rstrip() if " " in line.strip() else "")
    return ("# WordNet 3.0 licence\n\nThe WordNet-derived files here (`wordnet.json.gz`, the `wn_*` and `real_words` "
            "fields of `concepts.json.gz`) are derived from WordNet 3.0, under this licence (copied from the header "
            "of its `data.noun`):\n\n```\n" + "\n".join(lines).strip() + "\n```\n")


def real_words(net, *, min_len: int) -> list[str]:
    """WordNet's one-word noun lemmas of at least min_len letters: words the spelling corrector must not 'fix'
    at two edits because they are real words ("handy" is not a typo of "candy")."""
    return sorted(w for w in net.senses if " " not in w and len(w) >= min_len and w.isalpha())


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--src", type=Path, default=ROOT.parent / "shared" / "vocab")
    ap.add_argument("--out", type=Path, default=ROOT / "mapper" / "vocab" / "data")
    ap.add_argument("--wordnet", type=Path, default=Path("/usr/share/wordnet"),
                    help="WordNet 3.0 database folder (Debian package wordnet-base)")
    ap.add_argument("--no-vectors", action="store_true", help="write the concepts only")
    args = ap.parse_args(argv)
    for name in ("lvis_v1_categories.json", "ram_tag_list.txt"):
        if not (args.src / name).is_file():
            print(f"make_vocab: {args.src / name} is missing", file=sys.stderr)
            return 2
    args.out.mkdir(parents=True, exist_ok=True)
    concepts = build_concepts(args.src)
    from _wordnet import NounNet

    try:
        net = NounNet(args.wordnet)
    except FileNotFoundError as exc:
        print(f"make_vocab: {exc}", file=sys.stderr)
        return 2
    wn_counts = add_wordnet(concepts, net)
    body = {"format": "goslam-vocab", "version": 2,
            "sources": {"lvis_v1_categories.json": _sha(args.src / "lvis_v1_categories.json"),
                        "ram_tag_list.txt": _sha(args.src / "ram_tag_list.txt"),
                        "wordnet data.noun": _sha(args.wordnet / "data.noun")},
            "concepts": concepts, "real_words": real_words(net, min_len=7)}
    raw = json.dumps(body, separators=(",", ":"), sort_keys=True).encode()
    write_bytes_atomic(args.out / "concepts.json.gz", gzip.compress(raw, mtime=0))
    graph = wordnet_graph(concepts, net)
    write_bytes_atomic(args.out / "wordnet.json.gz",
                       gzip.compress(json.dumps(graph, separators=(",", ":"), sort_keys=True).encode(), mtime=0))
    write_bytes_atomic(args.out / "WORDNET_LICENSE.md", wordnet_license(args.wordnet).encode())
    lvis_n = sum(c["id"].startswith("lvis:") for c in concepts)
    print(f"concepts: {len(concepts)} ({lvis_n} LVIS, {len(concepts) - lvis_n} RAM-only), "
          f"{sum(len(c['forms']) for c in concepts)} surface forms, "
          f"{sum(bool(c['genus']) for c in concepts)} with a genus; WordNet: {wn_counts}")
    prov = f"""# mapper/vocab/data: provenance

Generated by `scripts/make_vocab.py` from `../shared/vocab` (do not edit by hand; rerun the script).

| file | derived from | licence |
|---|---|---|
| `concepts.json.gz` | `lvis_v1_categories.json` (LVIS v1 categories: names, synonyms, definitions, WordNet synsets; via Detic `datasets/metadata/lvis_v1_train_cat_info.json`), sha256 `{body['sources']['lvis_v1_categories.json']}`; `ram_tag_list.txt` (Recognize-Anything tag list), sha256 `{body['sources']['ram_tag_list.txt']}` | LVIS annotations CC BY 4.0 (Gupta, Dollar, Girshick, "LVIS: A Dataset for Large Vocabulary Instance Segmentation", CVPR 2019, lvisdataset.org); Detic metadata Apache-2.0 (facebookresearch/Detic); RAM tag list Apache-2.0 (xinyu1205/recognize-anything) |
| `concepts.json.gz` fields `wn_*`, `real_words` | WordNet 3.0 noun database (Debian `wordnet-base`, `/usr/share/wordnet/data.noun`, `index.noun`), sha256 of data.noun `{body['sources']['wordnet data.noun']}` | WordNet 3.0 licence (Princeton University; permission to use, copy, modify and distribute for any purpose; "WordNet 3.0 Copyright 2006 by Princeton University. All rights reserved.") |
| `wordnet.json.gz` | the same WordNet 3.0 noun database: every noun synset's first lemma and hypernyms, every lemma's senses (so every synset's full lemma set), the synset of each concept, and the gloss definitions of the synsets under 'physical entity' (example sentences dropped) | as above; the licence text is `WORDNET_LICENSE` beside it |
| `minilm.npz` | all-MiniLM-L6-v2 (Apache-2.0) vectors of the surface forms and definitions above | as above |

What was derived: names and synonyms normalised (lower case, '_' and '-' as spaces, parenthesised senses dropped
from the surface form: "bow (weapon)" is matched as "bow"); each definition's genus (its head noun phrase) added;
RAM tags that are an LVIS name or synonym folded into that concept.
"""
    write_bytes_atomic(args.out / "PROVENANCE.md", prov.encode())
    if not args.no_vectors:
        from mapper.embed import make_embedder
        from mapper.vocab._vectors import compute_vectors, save_vectors
        from mapper.vocab._vocab import Vocabulary

        vocab = Vocabulary.from_concepts(concepts, version=hashlib.sha256(raw).hexdigest()[:16])
        emb = make_embedder("minilm")
        vecs = compute_vectors(vocab, emb, progress=True)
        save_vectors(args.out / "minilm.npz", vecs, vocab=vocab, embedder=emb.name)
        print(f"vectors: {vecs.shape[0]} x {vecs.shape[1]} ({emb.name})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
