// Runs the real lcm-spy (lcm.spy.Spy from lcm.jar) in this JVM, lets it listen for a while, then
// reads its channel table (the Swing JTable lcm-spy shows) and prints one line per channel:
//   CHANNEL<TAB>TYPE<TAB>MESSAGES<TAB>UNDECODABLE
// Exit code 0 when every channel in the table has a decoded type and no undecodable message, and
// every channel named on the command line is present; 1 otherwise. Used by the lcm-spy system test
// under Xvfb; the screenshot is taken by the test script.
// Validate, then use (issue 16): the table's cells come from the network (channel names, counts).
// A cell that is not printable ASCII of at most 63 characters (LCM's channel limit) is rejected:
// printed as "<rejected: REASON>", counted per reason on the last line ("rejected cells: ..."),
// and fails the check, so a crafted channel name cannot forge or split a line of the table.
//   SpyCheck --self-test   checks the cell validation alone (no display, no LCM).
import java.awt.Component;
import java.awt.Container;
import java.awt.Frame;
import java.util.HashSet;
import java.util.Set;
import java.util.TreeMap;
import javax.swing.JTable;
import javax.swing.SwingUtilities;
import javax.swing.table.TableModel;

public class SpyCheck {
  static final int MAX_CELL = 63;
  static final TreeMap<String, Integer> rejects = new TreeMap<>();

  // The reason a table cell is rejected, or null when it may be printed as it is.
  static String cellProblem(Object cell) {
    if (cell == null) return "null";
    final String s = String.valueOf(cell);
    if (s.length() > MAX_CELL) return "too_long";
    for (int i = 0; i < s.length(); ++i) {
      final char c = s.charAt(i);
      if (c < 0x20 || c > 0x7E) return "not_printable";
    }
    return null;
  }

  // The cell as printed: itself when valid, else a marker naming the reason (counted).
  static String cell(Object value) {
    final String problem = cellProblem(value);
    if (problem == null) return String.valueOf(value);
    rejects.merge(problem, 1, Integer::sum);
    return "<rejected: " + problem + ">";
  }

  static int selfTest() {
    int failures = 0;
    final Object[][] cases = {
        {"POLIBOT_HEALTH", null}, {"polibot.health_t", null}, {"12", null},
        {"A\tpolibot.pose_t\t5\t0", "not_printable"}, {"X\nPOLIBOT_POSE", "not_printable"},
        {"caf\u00e9", "not_printable"}, {new String(new char[64]).replace('\0', 'a'), "too_long"},
        {null, "null"}};
    for (Object[] c : cases) {
      final String got = cellProblem(c[0]);
      final boolean ok = got == null ? c[1] == null : got.equals(c[1]);
      if (!ok) {
        System.out.println("FAIL: cellProblem(" + c[0] + ") = " + got + ", want " + c[1]);
        failures++;
      }
    }
    final String printed = cell("A\tB");
    if (!printed.equals("<rejected: not_printable>") || rejects.get("not_printable") != 1) {
      System.out.println("FAIL: a rejected cell is printed as " + printed + " / not counted");
      failures++;
    }
    System.out.println(failures == 0 ? "SpyCheck self-test passed" : "SpyCheck self-test failed");
    return failures == 0 ? 0 : 1;
  }

  static JTable findTable(Component c) {
    if (c instanceof JTable) return (JTable) c;
    if (c instanceof Container) {
      for (Component child : ((Container) c).getComponents()) {
        JTable t = findTable(child);
        if (t != null) return t;
      }
    }
    return null;
  }

  public static void main(String[] args) throws Exception {
    if (args.length == 1 && args[0].equals("--self-test")) System.exit(selfTest());
    if (args.length < 1) {
      System.err.println("usage: SpyCheck SECONDS [LCM_URL] [EXPECTED_CHANNEL...]");
      System.exit(2);
    }
    final int seconds = Integer.parseInt(args[0]);
    final String url = args.length > 1 ? args[1] : "udpm://239.255.76.67:7667?ttl=0";
    final Set<String> expected = new HashSet<>();
    for (int i = 2; i < args.length; ++i) expected.add(args[i]);
    lcm.spy.Spy.main(new String[] {"--lcm-url=" + url});
    Thread.sleep(seconds * 1000L);
    final StringBuilder out = new StringBuilder();
    final int[] bad = {0};
    final Set<String> seen = new HashSet<>();
    SwingUtilities.invokeAndWait(() -> {
      for (Frame f : Frame.getFrames()) {
        JTable t = findTable(f);
        if (t == null) continue;
        TableModel m = t.getModel();
        int typeCol = -1, numCol = -1, undecCol = -1, chanCol = -1;
        for (int c = 0; c < m.getColumnCount(); ++c) {
          String name = m.getColumnName(c).toLowerCase();
          if (name.startsWith("channel")) chanCol = c;
          else if (name.startsWith("type")) typeCol = c;
          else if (name.startsWith("num")) numCol = c;
          else if (name.startsWith("undecodable")) undecCol = c;
        }
        if (chanCol < 0) continue;  // not the channel table
        for (int r = 0; r < m.getRowCount(); ++r) {
          final int before = rejects.values().stream().mapToInt(Integer::intValue).sum();
          String ch = cell(m.getValueAt(r, chanCol));
          String type = typeCol >= 0 ? cell(m.getValueAt(r, typeCol)) : "";
          String num = numCol >= 0 ? cell(m.getValueAt(r, numCol)) : "?";
          String undec = undecCol >= 0 ? cell(m.getValueAt(r, undecCol)) : "0";
          final boolean rejected = rejects.values().stream().mapToInt(Integer::intValue).sum() > before;
          // LCM_SELF_TEST is liblcm's own start-up self-test message (not a stack channel).
          if (ch.equals("LCM_SELF_TEST")) continue;
          seen.add(ch);
          boolean ok = !rejected && type != null && !type.isEmpty() && !type.equals("null")
              && undec.trim().equals("0");
          if (!ok) bad[0]++;
          out.append(ch).append('\t').append(type).append('\t').append(num).append('\t').append(undec)
              .append(ok ? "" : "\tUNDECODED").append('\n');
        }
      }
    });
    System.out.print(out);
    for (String e : expected) {
      if (!seen.contains(e)) {
        System.out.println(e + "\t-\t0\t-\tMISSING");
        bad[0]++;
      }
    }
    if (!rejects.isEmpty()) System.out.println("rejected cells: " + rejects);
    System.out.flush();
    System.exit(bad[0] == 0 && !seen.isEmpty() ? 0 : 1);
  }
}
