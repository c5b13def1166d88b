"""Tests of the derivation package weldgen_derive: derivations, fastmath, the golden
diff of generated/ and the paper audit report."""
