"""Vocabulary-grounded text matching, shared by `mapper build` (the map's class names) and queryd (the query).

    packaged_vocabulary()   LVIS v1 categories (names, synonyms, definitions) + Recognize-Anything tags, shipped
                            in mapper/vocab/data (scripts/make_vocab.py; provenance in data/PROVENANCE.md)
    Resolver                text -> concepts (exact / head / spelling / modifiers / embedding)
    ClassMatcher            query -> the map's classes through shared concepts, hypernyms and text similarity;
                            verdict matched | absent (a known concept no class carries) | unknown
    class_concepts_for      what a map stores about its classes (config "class_concepts")
    packaged_hierarchy()    the WordNet 3.0 noun hierarchy (data/wordnet.json.gz): kinds, broader words and
                            siblings of words the concepts lack

Works with any TextEmbedder: vectors of the vocabulary are shipped for all-MiniLM-L6-v2 and computed once (then
cached) for any other.
"""
from ._errors import VocabularyFileError
from ._lexicon import SpellIndex, edit_distance_reference, genus_of, normalize
from ._matcher import (ClassMatch, ClassMatcher, ClassScore, ConceptHit, MatchConfig, Resolution, Resolver,
                       class_concepts_for)
from ._vectors import vocabulary_vectors
from ._vocab import Concept, Vocabulary, packaged_vocabulary
from ._wordnet import NounHierarchy, packaged_hierarchy

__all__ = ["VocabularyFileError", "SpellIndex", "edit_distance_reference", "genus_of", "normalize",
           "ClassMatch", "ClassMatcher", "ClassScore", "ConceptHit", "MatchConfig", "Resolution", "Resolver",
           "class_concepts_for", "vocabulary_vectors", "Concept", "Vocabulary", "packaged_vocabulary",
           "NounHierarchy", "packaged_hierarchy"]
