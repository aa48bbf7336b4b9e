//! The lineage tree: one node per cell, one edge per parent-daughter link (petgraph), exported as
//! Newick with NHX attributes (one tree per founder), as GraphViz, and as the ALife phylogeny data
//! standard's CSV (Lalejini et al. 2019: `id`, `ancestor_list`, `origin_time`, plus our traits).

use std::collections::HashMap;
use std::fmt::Write;

use petgraph::graph::{DiGraph, NodeIndex};
use petgraph::visit::EdgeRef;
use petgraph::Direction;

use crate::records::CellRecord;

/// The tree of every recorded cell.
pub struct Lineage {
    pub graph: DiGraph<CellRecord, ()>,
    roots: Vec<NodeIndex>,
}

impl Lineage {
    /// Builds the tree; records whose parent is missing become roots.
    pub fn build(records: &[CellRecord]) -> Lineage {
        let mut sorted: Vec<&CellRecord> = records.iter().collect();
        sorted.sort_by_key(|r| r.cell_id);
        let mut graph = DiGraph::new();
        let index: HashMap<u64, NodeIndex> = sorted.iter().map(|r| (r.cell_id, graph.add_node((*r).clone()))).collect();
        let mut roots = Vec::new();
        for r in &sorted {
            match r.parent_id.and_then(|p| index.get(&p)) {
                Some(&p) => {
                    graph.add_edge(p, index[&r.cell_id], ());
                }
                None => roots.push(index[&r.cell_id]),
            }
        }
        Lineage { graph, roots }
    }

    fn children(&self, n: NodeIndex) -> Vec<NodeIndex> {
        let mut c: Vec<NodeIndex> = self.graph.edges_directed(n, Direction::Outgoing).map(|e| e.target()).collect();
        c.sort_by_key(|&k| self.graph[k].cell_id);
        c
    }

    /// Newick with NHX attributes, one tree per founder and line; branch length = lifetime, s.
    pub fn newick(&self) -> String {
        let mut out = String::new();
        for &r in &self.roots {
            self.write_node(&mut out, r);
            out.push_str(";\n");
        }
        out
    }

    fn write_node(&self, out: &mut String, n: NodeIndex) {
        let kids = self.children(n);
        if !kids.is_empty() {
            out.push('(');
            for (k, &c) in kids.iter().enumerate() {
                if k > 0 {
                    out.push(',');
                }
                self.write_node(out, c);
            }
            out.push(')');
        }
        let r = &self.graph[n];
        let _ = write!(
            out,
            "c{}:{}[&&NHX:fate={}:generation={}:birth_s={}:dominant_birth={}:dominant_end={}]",
            r.cell_id,
            r.end.time_s - r.birth.time_s,
            r.fate,
            r.generation,
            r.birth.time_s,
            r.birth.dominant(),
            r.end.dominant()
        );
    }

    /// ALife standard phylogeny CSV, one row per cell in id order; `ancestor_list` is `[parent]`, or
    /// `[none]` for a founder; times in s, areas in µm², `cycle_time_s` empty unless the cell divided.
    pub fn alife_csv(&self) -> String {
        let mut out = String::from(
            "id,ancestor_list,origin_time,destruction_time,generation,fate,dominant_at_birth,area_birth_um2,area_end_um2,cycle_time_s\n",
        );
        let mut nodes: Vec<&CellRecord> = self.graph.node_weights().collect();
        nodes.sort_by_key(|r| r.cell_id);
        for r in nodes {
            let ancestor = r.parent_id.map_or("none".to_owned(), |p| p.to_string());
            let cycle = if r.fate == "divided" { (r.end.time_s - r.birth.time_s).to_string() } else { String::new() };
            let _ = writeln!(
                out,
                "{},[{ancestor}],{},{},{},{},{},{},{},{cycle}",
                r.cell_id,
                r.birth.time_s,
                r.end.time_s,
                r.generation,
                r.fate,
                r.birth.dominant(),
                r.birth.area_um2,
                r.end.area_um2
            );
        }
        out
    }

    /// GraphViz, nodes coloured by the dominant morphogen at birth.
    pub fn dot(&self) -> String {
        let mut out = String::from("digraph lineage {\n  node [shape=box, style=filled];\n");
        for n in self.graph.node_indices() {
            let r = &self.graph[n];
            let colour = match r.birth.dominant() {
                "g1" => "#f4a6a0",
                "g2" => "#a0b8f4",
                _ => "#dddddd",
            };
            let _ = writeln!(
                out,
                "  c{} [label=\"{}\\n{} g{}\\n{:.0}-{:.0} s\", fillcolor=\"{colour}\"];",
                r.cell_id, r.cell_id, r.fate, r.generation, r.birth.time_s, r.end.time_s
            );
        }
        for e in self.graph.edge_references() {
            let _ = writeln!(out, "  c{} -> c{};", self.graph[e.source()].cell_id, self.graph[e.target()].cell_id);
        }
        out.push_str("}\n");
        out
    }
}
