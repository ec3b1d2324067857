"""What kt_inverse's figure scripts (kt_plot_csv, kt_plot_loss_history, kt_plot_tip_scatter) share: the CSV read
under kt_cosserat_sim's input_file rules, the PNG written under its output_file rules, and the messages and exit
statuses of the steps between. Installed beside the scripts, which import it from their own folder."""
import csv
import io
import sys

IMPORT_HINT = 'build the workspace and source its setup.bash'


class BadInput(Exception):
    """An input or output a script refuses; the message says why."""


def read_input(path, max_bytes, limit):
    """The bytes of the CSV at path (kt_cosserat_sim's input_file.read_bytes), refusals as BadInput."""
    from kt_cosserat_sim import input_file
    try:
        return input_file.read_bytes(path, max_bytes, limit)
    except input_file.Refused as e:
        raise BadInput(str(e))


def csv_rows(path, columns, max_bytes, limit):
    """(line number, fields) of each row of the CSV at path (UTF-8, read by read_input) after its header, which must
    be columns; every row of len(columns) fields. Raises BadInput."""
    data = read_input(path, max_bytes, limit)
    try:
        rows = csv.reader(io.TextIOWrapper(io.BytesIO(data), encoding='utf-8', errors='strict', newline=''))
        header = next(rows, None)
        if header != columns:
            raise BadInput('%s: line 1 must be the header %s, not %s' %
                           (path, ','.join(columns), 'empty' if header is None else ','.join(header)))
        for row in rows:
            if len(row) != len(columns):
                raise BadInput('%s line %d: %d fields, expected %d' % (path, rows.line_num, len(row), len(columns)))
            yield rows.line_num, row
    except (csv.Error, UnicodeDecodeError) as e:
        raise BadInput('%s: malformed CSV: %s' % (path, e))


def figure_writer(figure, dpi):
    """The fill(f) that writes the matplotlib figure to f as a PNG of dpi dots per inch."""
    return lambda f: figure.savefig(f, format='png', dpi=dpi)


def run(prog, source, out, force, read, draw, refused_status):
    """Writes the figure out of the CSV source and returns the exit status: 0 written; refused_status an input or
    output refused; 1 kt_cosserat_sim or matplotlib missing, or a write that failed. The output is checked first, so
    that a refused one is said before the input is read; read() returns the data (raises BadInput), draw(data) the
    fill(f) that writes the PNG to a binary file (raises BadInput, ImportError without matplotlib). Nothing is written
    on an error."""
    try:
        from kt_cosserat_sim import output_file  # the Python tools' file writer (kt_cosserat_sim/docs/tools.md)
    except ImportError:
        print('%s: cannot import kt_cosserat_sim.output_file: %s' % (prog, IMPORT_HINT), file=sys.stderr)
        return 1
    try:
        problem = output_file.output_problem(out, force, inputs=(source,))
        if problem:
            raise BadInput(problem)
        fill = draw(read())
        output_file.write_file(out, fill, force=force, inputs=(source,))
    except (BadInput, output_file.Refused) as e:
        print('%s: %s' % (prog, e), file=sys.stderr)
        return refused_status
    except ImportError as e:
        print("%s: cannot import matplotlib (Debian's python3-matplotlib): %s; %s is not drawn" % (prog, e, out),
              file=sys.stderr)
        return 1
    except OSError as e:
        print('%s: cannot write %s: %s' % (prog, out, e.strerror), file=sys.stderr)
        return 1
    return 0
