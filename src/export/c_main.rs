//! The program of `pwac export c --main` (docs/export.md): one state per line on stdin, one
//! line per state on stdout — `input u1 … um`, `goal` or `outside`, then `| cell C q Q rank
//! R` where a cell was located. A blank line (or `reset`) starts a new run; `--time` replays
//! the states read in a loop and prints the step's time per call; `--info` prints the tables'
//! size. It uses the standard library (stdio, stdlib, time), which the controller does not.

use super::tables::Tables;

/// The most states `--time` keeps (a static buffer: the program allocates nothing either).
const TIME_MAX_STATES: usize = 100_000;

/// The text of `<id>_main.c`.
pub(super) fn program(t: &Tables, id: &str, up: &str) -> String {
    let nx = t.state_variables.len();
    let cells = t.cells.len();
    format!(
        r#"/* {id}_main.c: a small driver of {id}.h (docs/export.md). Build:
 *   cc -std=c99 -O2 {id}.c {id}_main.c -lm -o {id}
 * Usage: {id} [--time | --info] < states.txt
 * Each line of stdin is one state x, {nx} numbers separated by spaces or commas; a blank line
 * or `reset` starts a new run ({id}_init). Each state prints one line:
 *   input u_1 ... u_m | cell C q Q rank R
 *   goal | cell C q Q rank 0
 *   outside
 *   error: <why>          (a line that is not a state; the exit status is then 1)
 * --time reads the states (at most {max}), replays them in a loop for about a second and
 * prints the mean time of one {id}_step call; --info prints the tables' size.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "{id}.h"

#define MAX_STATES {max}

static double states[MAX_STATES][{up}_NX];
static int resets[MAX_STATES];

/* Parses a state from line; returns 1 and fills x, or 0. */
static int parse_state(const char *line, double *x)
{{
    const char *p = line;
    int j;
    for (j = 0; j < {up}_NX; ++j) {{
        char *end;
        while (*p == ' ' || *p == '\t' || *p == ',') {{
            ++p;
        }}
        x[j] = strtod(p, &end);
        if (end == p) {{
            return 0;
        }}
        p = end;
    }}
    while (*p == ' ' || *p == '\t' || *p == ',' || *p == '\r' || *p == '\n') {{
        ++p;
    }}
    return *p == '\0';
}}

/* Is line blank or `reset`? */
static int is_reset(const char *line)
{{
    const char *p = line;
    while (*p == ' ' || *p == '\t' || *p == '\r' || *p == '\n') {{
        ++p;
    }}
    return *p == '\0' || strncmp(p, "reset", 5) == 0;
}}

static void print_step({id}_ctrl *c, int status, const double *u)
{{
    int j;
    if (status == {up}_OUTSIDE) {{
        printf("outside\n");
        return;
    }}
    if (status == {up}_GOAL) {{
        printf("goal");
    }} else {{
        printf("input");
        for (j = 0; j < {up}_NU; ++j) {{
            printf(" %.17g", u[j]);
        }}
    }}
    printf(" | cell %lu q %lu rank %lu\n", c->cell, c->q, c->rank);
}}

/* --time: the states of stdin replayed until about a second has passed. */
static int time_steps(void)
{{
    char line[4096];
    double u[{up}_NU + 1];
    long n = 0, calls = 0, i;
    int pending_reset = 1;
    unsigned long sink = 0;
    clock_t start, now;
    {id}_ctrl c;
    while (fgets(line, sizeof line, stdin) != NULL) {{
        if (is_reset(line)) {{
            pending_reset = 1;
        }} else if (n < MAX_STATES && parse_state(line, states[n])) {{
            resets[n] = pending_reset;
            pending_reset = 0;
            ++n;
        }}
    }}
    if (n == 0) {{
        fprintf(stderr, "--time: no state read\n");
        return 1;
    }}
    start = clock();
    do {{
        for (i = 0; i < n; ++i) {{
            if (resets[i]) {{
                {id}_init(&c);
            }}
            sink += (unsigned long){id}_step(&c, states[i], u);
        }}
        calls += n;
        now = clock();
    }} while ((double)(now - start) < 1.0 * CLOCKS_PER_SEC);
    printf("%.1f ns per step over %ld calls (%ld states, {cells} cells, checksum %lu)\n",
           1e9 * (double)(now - start) / CLOCKS_PER_SEC / (double)calls, calls, n, sink);
    return 0;
}}

int main(int argc, char **argv)
{{
    char line[4096];
    double x[{up}_NX];
    double u[{up}_NU + 1];
    int failed = 0;
    {id}_ctrl c;
    if (argc > 1 && strcmp(argv[1], "--time") == 0) {{
        return time_steps();
    }}
    if (argc > 1 && strcmp(argv[1], "--info") == 0) {{
        printf("cells {cells} table_bytes %lu\n", {id}_table_bytes);
        return 0;
    }}
    if (argc > 1) {{
        fprintf(stderr, "usage: %s [--time | --info] < states\n", argv[0]);
        return 2;
    }}
    {id}_init(&c);
    while (fgets(line, sizeof line, stdin) != NULL) {{
        if (is_reset(line)) {{
            {id}_init(&c);
            printf("reset\n");
        }} else if (parse_state(line, x)) {{
            print_step(&c, {id}_step(&c, x, u), u);
        }} else {{
            printf("error: expected {nx} numbers\n");
            failed = 1;
        }}
    }}
    return failed;
}}
"#,
        max = TIME_MAX_STATES,
    )
}
