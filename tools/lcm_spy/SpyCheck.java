// Runs the real lcm-spy (lcm.spy.Spy from lcm.jar) in this JVM, lets it listen for a while, then
// reads its channel table (the Swing JTable lcm-spy shows) and prints one line per channel:
//   CHANNEL<TAB>TYPE<TAB>MESSAGES<TAB>UNDECODABLE
// Exit code 0 when every channel in the table has a decoded type and no undecodable message, and
// every channel named on the command line is present; 1 otherwise. Used by the lcm-spy system test
// under Xvfb; the screenshot is taken by the test script.
import java.awt.Component;
import java.awt.Container;
import java.awt.Frame;
import java.util.HashSet;
import java.util.Set;
import javax.swing.JTable;
import javax.swing.SwingUtilities;
import javax.swing.table.TableModel;

public class SpyCheck {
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
        for (int r = 0; r < m.getRowCount(); ++r) {
          String ch = String.valueOf(m.getValueAt(r, chanCol));
          String type = typeCol >= 0 ? String.valueOf(m.getValueAt(r, typeCol)) : "";
          String num = numCol >= 0 ? String.valueOf(m.getValueAt(r, numCol)) : "?";
          String undec = undecCol >= 0 ? String.valueOf(m.getValueAt(r, undecCol)) : "0";
          // LCM_SELF_TEST is liblcm's own start-up self-test message (not a stack channel).
          if (ch.equals("LCM_SELF_TEST")) continue;
          seen.add(ch);
          boolean ok = type != null && !type.isEmpty() && !type.equals("null") && undec.trim().equals("0");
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
    System.out.flush();
    System.exit(bad[0] == 0 && !seen.isEmpty() ? 0 : 1);
  }
}
