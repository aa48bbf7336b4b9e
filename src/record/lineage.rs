//! The lineage tree: one node per cell, one edge per parent-daughter link (petgraph), exported as
//! Newick with NHX attributes (one tree per founder), as GraphViz, and as the ALife phylogeny data
//! standard's CSV (Lalejini et al. 2019: `id`, `ancestor_list`, `origin_time`, plus our traits).

use std::collections::HashMap;
use std::io::{self, Write};

use petgraph::graph::{DiGraph, NodeIndex};
use petgraph::visit::EdgeRef;
use petgraph::Direction;

use crate::cell::fate::Fate;
use crate::cell::rows::CellRecord;

/// A cell of the tree: its id and the key under which [`Labels`] finds its record.
#[derive(Debug, Clone, Copy)]
pub struct Node {
    pub id: u64,
    pub key: usize,
}

/// The record of the cell under a key (records stay where they are kept, not in the tree).
pub type Labels<'l> = dyn Fn(usize) -> io::Result<CellRecord> + 'l;

/// The tree of every recorded cell.
pub struct Lineage {
    pub graph: DiGraph<Node, ()>,
    roots: Vec<NodeIndex>,
}

impl Lineage {
    /// Builds the tree from (id, parent id, key) of every cell, given in [`CellRecord::order`]
    /// (the order of the exports), or the first error met reading them; cells whose parent is
    /// missing become roots. The graph is allocated at its final size, since it holds a node for
    /// every recorded cell.
    pub fn build<E>(
        cells: impl ExactSizeIterator<Item = Result<(u64, Option<u64>, usize), E>>,
    ) -> Result<Lineage, E> {
        let mut graph = DiGraph::with_capacity(cells.len(), cells.len());
        let parents: Vec<Option<u64>> = cells
            .map(|cell| {
                let (id, parent, key) = cell?;
                graph.add_node(Node { id, key });
                Ok(parent)
            })
            .collect::<Result<_, E>>()?;
        let index: HashMap<u64, NodeIndex> =
            graph.node_indices().map(|n| (graph[n].id, n)).collect();
        let mut roots = Vec::new();
        for (n, parent) in graph.node_indices().zip(parents) {
            match parent.and_then(|p| index.get(&p)) {
                Some(&p) => {
                    graph.add_edge(p, n, ());
                }
                None => roots.push(n),
            }
        }
        Ok(Lineage { graph, roots })
    }

    fn children(&self, n: NodeIndex) -> Vec<NodeIndex> {
        let mut c: Vec<NodeIndex> =
            self.graph.edges_directed(n, Direction::Outgoing).map(|e| e.target()).collect();
        c.sort_by_key(|&k| self.graph[k].id);
        c
    }

    /// Newick with NHX attributes, one tree per founder and line; branch length = lifetime, s. A
    /// lineage with no cell yet (an early checkpoint) is the empty tree, `;`. Written without
    /// recursion, so that a lineage of any depth fits the stack.
    pub fn newick(&self, out: &mut dyn Write, label: &Labels) -> io::Result<()> {
        if self.roots.is_empty() {
            return writeln!(out, ";");
        }
        enum Visit {
            Enter(NodeIndex),
            Text(char),
            Label(NodeIndex),
        }
        for &root in &self.roots {
            let mut todo = vec![Visit::Enter(root)];
            while let Some(visit) = todo.pop() {
                match visit {
                    Visit::Enter(n) => {
                        let kids = self.children(n);
                        todo.push(Visit::Label(n));
                        if !kids.is_empty() {
                            todo.push(Visit::Text(')'));
                            for (k, &c) in kids.iter().enumerate().rev() {
                                todo.push(Visit::Enter(c));
                                if k > 0 {
                                    todo.push(Visit::Text(','));
                                }
                            }
                            todo.push(Visit::Text('('));
                        }
                    }
                    Visit::Text(c) => write!(out, "{c}")?,
                    Visit::Label(n) => write_label(out, &label(self.graph[n].key)?)?,
                }
            }
            writeln!(out, ";")?;
        }
        Ok(())
    }

    /// ALife standard phylogeny CSV, one row per cell in [`CellRecord::order`] (ancestors first);
    /// `ancestor_list` is `[parent]`, or `[none]` for a founder; times in s, areas in µm²,
    /// `cycle_time_s` empty unless the cell divided.
    pub fn alife_csv(&self, out: &mut dyn Write, label: &Labels) -> io::Result<()> {
        writeln!(
            out,
            "id,ancestor_list,origin_time,destruction_time,generation,fate,dominant_at_birth,area_birth_um2,area_end_um2,cycle_time_s",
        )?;
        for node in self.graph.node_weights() {
            let r = label(node.key)?;
            let ancestor = r.parent_id.map_or("none".to_owned(), |p| p.to_string());
            let cycle = if r.fate == Fate::Divided {
                (r.end.time_s - r.birth.time_s).to_string()
            } else {
                String::new()
            };
            writeln!(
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
            )?;
        }
        Ok(())
    }

    /// GraphViz: each node labelled with its id, fate, generation and dominant morphogen at birth
    /// (g1, g2 or none) and lifetime, and coloured by that morphogen.
    pub fn dot(&self, out: &mut dyn Write, label: &Labels) -> io::Result<()> {
        writeln!(out, "digraph lineage {{\n  node [shape=box, style=filled];")?;
        for node in self.graph.node_weights() {
            let r = label(node.key)?;
            let colour = match r.birth.dominant() {
                "g1" => "#f4a6a0",
                "g2" => "#a0b8f4",
                _ => "#dddddd",
            };
            writeln!(
                out,
                "  c{} [label=\"{}\\n{}, generation {}, born {}\\n{:.0}-{:.0} s\", fillcolor=\"{colour}\"];",
                r.cell_id,
                r.cell_id,
                r.fate,
                r.generation,
                r.birth.dominant(),
                r.birth.time_s,
                r.end.time_s
            )?;
        }
        for e in self.graph.edge_references() {
            writeln!(out, "  c{} -> c{};", self.graph[e.source()].id, self.graph[e.target()].id)?;
        }
        writeln!(out, "}}")
    }
}

fn write_label(out: &mut dyn Write, r: &CellRecord) -> io::Result<()> {
    write!(
        out,
        "c{}:{}[&&NHX:fate={}:generation={}:birth_s={}:dominant_birth={}:dominant_end={}]",
        r.cell_id,
        r.end.time_s - r.birth.time_s,
        r.fate,
        r.generation,
        r.birth.time_s,
        r.birth.dominant(),
        r.end.dominant()
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cell::rows::Moment;
    use crate::population::identity::Identity;

    fn text(write: impl FnOnce(&mut dyn Write) -> io::Result<()>) -> String {
        let mut out = Vec::new();
        write(&mut out).unwrap();
        String::from_utf8(out).unwrap()
    }

    /// The tree of `cells`, listed in their order.
    fn tree(cells: &[CellRecord]) -> Lineage {
        let mut order: Vec<usize> = (0..cells.len()).collect();
        order.sort_by_key(|&k| cells[k].order());
        let listed = order
            .into_iter()
            .map(|k| Ok::<_, std::convert::Infallible>((cells[k].cell_id, cells[k].parent_id, k)));
        Lineage::build(listed).unwrap_or_else(|never| match never {})
    }

    /// A lineage of `depth` divisions: at each one a followed daughter and an unfollowed sister.
    fn lineage(depth: u32) -> Vec<CellRecord> {
        let at = |t: f64| Moment { time_s: t, length_um: 1.0, area_um2: 1.0, g1: 1.0, g2: 0.0 };
        let record = |c: Identity, fate: Fate| CellRecord {
            cell_id: c.id,
            parent_id: c.parent,
            founder_id: c.founder,
            generation: c.generation,
            birth: at(f64::from(c.generation)),
            end: at(f64::from(c.generation) + if fate == Fate::Divided { 1.0 } else { 0.0 }),
            fate,
            ending: None,
            doubling_time_s: 300.0,
            signs: Default::default(),
            counters: Default::default(),
        };
        let (mut cell, mut out) = (Identity::founder(0), Vec::new());
        for _ in 0..depth {
            out.push(record(cell, Fate::Divided));
            out.push(record(cell.daughter(1), Fate::Unfollowed));
            cell = cell.daughter(0);
        }
        out.push(record(cell, Fate::Alive));
        out
    }

    #[test]
    fn newick_nests_each_generation_inside_its_parent() {
        let cells = lineage(2);
        let [f, _, a, _, _] = [0, 1, 2, 3, 4].map(|k| cells[k].cell_id);
        let newick = text(|w| tree(&cells).newick(w, &|k| Ok(cells[k].clone())));
        let names: Vec<&str> = newick
            .split(['(', ')', ','])
            .filter(|s| !s.is_empty())
            .map(|s| &s[..s.find(':').unwrap()])
            .collect();
        assert!(newick.starts_with("((") && newick.ends_with(";\n"), "{newick}");
        assert_eq!(names.len(), 5);
        assert_eq!(
            names.last().copied(),
            Some(format!("c{f}").as_str()),
            "the founder closes the tree"
        );
        assert!(
            newick.contains(&format!(")c{a}:")),
            "the generation-1 cell closes its daughters: {newick}"
        );
    }

    /// A checkpoint taken before any life ended still writes a tree that Newick readers accept.
    #[test]
    fn an_empty_lineage_is_the_empty_newick_tree() {
        let newick = text(|w| tree(&[]).newick(w, &|_| unreachable!("no cell to label")));
        assert_eq!(newick, ";\n");
    }

    /// Far deeper than a recursive writer's stack allows on a 256 KiB thread.
    #[test]
    fn a_ten_thousand_generation_lineage_writes_every_format() {
        let cells = lineage(10_000);
        let written = std::thread::Builder::new()
            .stack_size(256 << 10)
            .spawn(move || {
                let (tree, label) = (tree(&cells), |k: usize| Ok(cells[k].clone()));
                let lines = |s: String| s.lines().count();
                let csv = lines(text(|w| tree.alife_csv(w, &label)));
                (text(|w| tree.newick(w, &label)), csv, lines(text(|w| tree.dot(w, &label))))
            })
            .unwrap()
            .join()
            .expect("no stack overflow");
        let (newick, csv_rows, dot_lines) = written;
        assert_eq!(newick.matches('(').count(), 10_000);
        assert_eq!(newick.matches(')').count(), 10_000);
        assert_eq!(newick.matches("[&&NHX").count(), 20_001);
        assert_eq!(csv_rows, 1 + 20_001);
        assert_eq!(dot_lines, 2 + 20_001 + 20_000 + 1);
    }
}
