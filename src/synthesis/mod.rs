//! Controllers (DESIGN.md §3 "Controllers"): the paper's K_M for region automata and the
//! game controller on the product of A_M with the minimal DFA.
