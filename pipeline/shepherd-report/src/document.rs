//! The report as a list of blocks, rendered to Markdown and to self-contained HTML from
//! the same content.

use crate::figures::Rendered;
use crate::table::Table;

/// One block of the report.
#[derive(Debug, Clone)]
pub enum Block {
    Heading(u8, String),
    /// Plain text; `backticks` mark code.
    Paragraph(String),
    Bullets(Vec<String>),
    Table(Table),
    Figure(Rendered),
    /// An episode player (HTML only; Markdown points to its frame strip).
    Player(Player),
}

/// An episode player: the page animates `data_json` (see `player.js` for its shape).
#[derive(Debug, Clone)]
pub struct Player {
    /// The element id, unique in the page.
    pub id: String,
    pub title: String,
    pub data_json: String,
    /// The stem of the frame-strip figure that stands in for it in Markdown.
    pub strip: String,
}

/// The player's script, inlined once into a page with players (no network, no library).
const PLAYER_JS: &str = include_str!("player.js");

#[derive(Debug, Clone, Default)]
pub struct Document {
    pub title: String,
    pub blocks: Vec<Block>,
}

/// Markdown.
pub fn to_markdown(doc: &Document) -> String {
    let mut out = format!("# {}\n\n", doc.title);
    for block in &doc.blocks {
        match block {
            Block::Heading(level, text) => {
                out += &format!("{} {text}\n\n", "#".repeat(*level as usize));
            }
            Block::Paragraph(text) => out += &format!("{text}\n\n"),
            Block::Bullets(items) => {
                for item in items {
                    out += &format!("- {item}\n");
                }
                out += "\n";
            }
            Block::Table(table) => out += &markdown_table(table),
            Block::Player(p) => {
                out += &format!(
                    "*{} plays in `report.html`, the three dogs in sync; its frames are in \
                     [the strip below](figures/{}.png).*\n\n",
                    p.title, p.strip
                );
            }
            Block::Figure(fig) => {
                out += &format!(
                    "![{}](figures/{}.svg)\n\n*{}* ([PNG](figures/{}.png))\n\n",
                    fig.stem, fig.stem, fig.caption, fig.stem
                );
            }
        }
    }
    out
}

fn markdown_table(table: &Table) -> String {
    let cell = |s: &str| s.replace('|', "\\|");
    let mut out = format!("**{}** (`tables/{}.csv`)\n\n", table.title, table.stem);
    out += &format!(
        "| {} |\n",
        table
            .header
            .iter()
            .map(|h| cell(h))
            .collect::<Vec<_>>()
            .join(" | ")
    );
    let aligns: Vec<&str> = (0..table.header.len())
        .map(|i| {
            if table.rows.iter().any(|r| r[i].numeric()) {
                "---:"
            } else {
                "---"
            }
        })
        .collect();
    out += &format!("| {} |\n", aligns.join(" | "));
    for row in &table.rows {
        out += &format!(
            "| {} |\n",
            row.iter()
                .map(|v| cell(&v.display()))
                .collect::<Vec<_>>()
                .join(" | ")
        );
    }
    if let Some(note) = &table.note {
        out += &format!("\n{note}\n");
    }
    out + "\n"
}

/// Escapes text for HTML and turns `code` into `<code>`.
fn inline_html(text: &str) -> String {
    let escaped = text
        .replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;");
    let mut out = String::new();
    for (i, part) in escaped.split('`').enumerate() {
        if i % 2 == 1 {
            out += &format!("<code>{part}</code>");
        } else {
            out += part;
        }
    }
    out
}

const STYLE: &str = "body{font-family:DejaVu Sans,Helvetica,Arial,sans-serif;max-width:1100px;\
margin:2em auto;padding:0 1em;color:#222;line-height:1.45}\
h1{font-size:1.7em}h2{border-bottom:1px solid #ccc;padding-bottom:.2em;margin-top:2em}\
table{border-collapse:collapse;margin:.5em 0 1.5em;font-size:.85em;display:block;overflow-x:auto}\
th,td{border:1px solid #ccc;padding:.25em .45em;vertical-align:top}th{background:#f2f2f2;font-weight:600}\
td.n{text-align:right;font-variant-numeric:tabular-nums;white-space:nowrap}\
caption{text-align:left;font-weight:bold;padding:.3em 0}\
figure{margin:1em 0 2em}figure svg{max-width:100%;height:auto;border:1px solid #eee}\
figcaption{font-size:.9em;color:#444;margin-top:.3em}code{background:#f4f4f4;padding:0 .2em}\
p.note{font-size:.85em;color:#555;margin-top:-1em}\
figure.player .lanes{display:flex;flex-wrap:wrap;gap:.6em}figure.player .lane{font-size:.85em}\
figure.player canvas{border:1px solid #ddd;display:block}\
figure.player .controls{margin:.4em 0;display:flex;gap:.8em;align-items:center}\
figure.player input.step{flex:1}";

/// Self-contained HTML: styles inline, every figure an inline SVG.
pub fn to_html(doc: &Document) -> String {
    let mut out = format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
         <title>{}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n<h1>{}</h1>\n",
        inline_html(&doc.title),
        inline_html(&doc.title)
    );
    for block in &doc.blocks {
        match block {
            Block::Heading(level, text) => {
                out += &format!("<h{level}>{}</h{level}>\n", inline_html(text));
            }
            Block::Paragraph(text) => out += &format!("<p>{}</p>\n", inline_html(text)),
            Block::Bullets(items) => {
                out += "<ul>\n";
                for item in items {
                    out += &format!("<li>{}</li>\n", inline_html(item));
                }
                out += "</ul>\n";
            }
            Block::Table(table) => out += &html_table(table),
            Block::Player(p) => {
                out += &format!(
                    "<figure class=\"player\" id=\"{}\" aria-label=\"{}\">\n\
                     <div class=\"lanes\"></div>\n<div class=\"controls\">\
                     <button type=\"button\" class=\"play\">Play</button>\
                     <input type=\"range\" class=\"step\" min=\"0\" max=\"0\" value=\"0\">\
                     <span class=\"now\">step 0</span><label>speed <select class=\"speed\">\
                     <option value=\"10\">1×</option><option value=\"50\" selected>5×</option>\
                     <option value=\"200\">20×</option></select></label></div>\n\
                     <script type=\"application/json\" class=\"data\">{}</script>\n</figure>\n",
                    p.id,
                    inline_html(&p.title),
                    // Nothing in the data may close the script element.
                    p.data_json.replace("</", "<\\/")
                );
            }
            Block::Figure(fig) => {
                let svg = fig
                    .svg
                    .trim_start_matches(|c: char| c != '<')
                    .trim_start_matches("<?xml version=\"1.0\" encoding=\"UTF-8\"?>")
                    .trim();
                out += &format!(
                    "<figure id=\"{}\">\n{svg}\n<figcaption>{}</figcaption>\n</figure>\n",
                    fig.stem,
                    inline_html(&fig.caption)
                );
            }
        }
    }
    if doc.blocks.iter().any(|b| matches!(b, Block::Player(_))) {
        out += &format!("<script>\n{PLAYER_JS}</script>\n");
    }
    out + "</body>\n</html>\n"
}

fn html_table(table: &Table) -> String {
    let mut out = format!(
        "<table id=\"{}\">\n<caption>{} <code>tables/{}.csv</code></caption>\n<tr>",
        table.stem,
        inline_html(&table.title),
        table.stem
    );
    for h in &table.header {
        out += &format!("<th>{}</th>", inline_html(h));
    }
    out += "</tr>\n";
    for row in &table.rows {
        out += "<tr>";
        for v in row {
            let class = if v.numeric() { " class=\"n\"" } else { "" };
            out += &format!("<td{class}>{}</td>", inline_html(&v.display()));
        }
        out += "</tr>\n";
    }
    out += "</table>\n";
    if let Some(note) = &table.note {
        out += &format!("<p class=\"note\">{}</p>\n", inline_html(note));
    }
    out
}
