//! A monitor server stopped mid-run and started again on the same port: the client reconnects, runs the
//! interrupted run again and finishes.

use std::sync::mpsc;

use monitor_server::BackgroundServer;
use robot_client::{ControlPeriodRecord, DiscardedRun, LearningObserver, learn};

use crate::util::{
    BALL_CHASING_ALONE, learn_options, link, server_config, small_learning, start_server,
    temporary_dir,
};

/// Pauses the client at one control period until the test has restarted the server.
struct PauseAt {
    period: u64,
    seen: u64,
    paused: mpsc::Sender<()>,
    resume: mpsc::Receiver<()>,
    discarded: mpsc::Sender<DiscardedRun>,
}

impl LearningObserver for PauseAt {
    fn on_control_period(&mut self, _record: &ControlPeriodRecord) {
        self.seen += 1;
        if self.seen == self.period {
            self.paused.send(()).unwrap();
            self.resume.recv().unwrap();
        }
    }

    fn on_discarded_run(&mut self, record: &DiscardedRun) {
        self.discarded.send(record.clone()).unwrap();
    }
}

#[test]
fn the_client_reconnects_to_a_restarted_server_and_finishes() {
    let server = BackgroundServer::start(server_config(3, false)).unwrap();
    let address = server.address();
    let out = temporary_dir("reconnect");
    let (paused_tx, paused) = mpsc::channel();
    let (resume, resume_rx) = mpsc::channel();
    let (discarded_tx, discarded) = mpsc::channel();
    let observer = PauseAt {
        period: 150,
        seen: 0,
        paused: paused_tx,
        resume: resume_rx,
        discarded: discarded_tx,
    };
    let options = learn_options(
        small_learning(3, 2, BALL_CHASING_ALONE),
        address,
        out.clone(),
    );
    let client = std::thread::spawn(move || learn(options, observer));

    paused.recv().expect("the client reaches the pause");
    server.stop();
    let restarted =
        BackgroundServer::start_on(address, server_config(3, false)).expect("the same port again");
    resume.send(()).unwrap();

    let outcome = client
        .join()
        .unwrap()
        .expect("the client finishes after reconnecting");
    assert!(outcome.summary.finished);
    assert_eq!(
        outcome.summary.runs_scored, 8,
        "every individual scored once, none from partial data"
    );
    assert!(outcome.summary.runs_discarded >= 1);
    let record = discarded
        .try_recv()
        .expect("the interrupted run was discarded");
    assert!(record.reason.contains("lost"), "{}", record.reason);
    drop(restarted);
    std::fs::remove_dir_all(out).unwrap();
}

/// A link the client counts as lost while the monitor still holds it (a monitor frozen past the link timeout, then
/// continued): the client takes its own robot back, since it closes the old connection before it opens the new
/// one; the monitor would refuse a second connection for a robot still owned.
#[test]
fn a_client_whose_link_is_still_open_at_the_monitor_takes_its_own_robot_back() {
    use robot_client::link::{TcpBody, TcpMonitor};
    use robot_client::{Body, Monitor};
    use sim::WalkingCommand;

    let server = start_server(3, false);
    let address = server.address();
    let mut body = TcpBody::connect(link(address), None).expect("the robot's session");
    let mut monitor = TcpMonitor::connect(link(address)).expect("the observer's session");
    body.walk(WalkingCommand::MoveForward).expect("a period");
    body.reconnect()
        .expect("the robot's own body, taken back over a new connection");
    monitor.reconnect().expect("a new observer's session");
    let sensed = body
        .walk(WalkingCommand::MoveForward)
        .expect("a period over the new link");
    assert!(sensed.step >= 1);
    monitor.positions().expect("the monitor over its new link");
    server.stop();
}

/// An observer's session that the monitor closed for idleness (an observer asks only at a run's ends, and may wait
/// long meanwhile at a lockstep barrier) is opened again at its next request, which is answered: the monitor is
/// there, so nothing counts as a lost link.
#[test]
fn an_observer_session_closed_for_idleness_is_opened_again_and_answers() {
    use crate::raw_client::{RawClient, expect_error};
    use protocol::ErrorCode;
    use robot_client::Monitor;
    use robot_client::link::TcpMonitor;

    let server = BackgroundServer::start(monitor_server::Config {
        idle_timeout: std::time::Duration::from_millis(300),
        ..server_config(3, false)
    })
    .unwrap();
    let mut monitor = TcpMonitor::connect(link(server.address())).expect("the observer's session");
    // Opened after the monitor's session said its last word: its idle notice means that one is closed too.
    let mut clock = RawClient::hello(server.address(), "observer");
    let notice = clock.receive().expect("an idle-timeout notice");
    expect_error(&notice, None, ErrorCode::IdleTimeout);
    monitor
        .positions()
        .expect("the positions, over a session opened again");
    server.stop();
}

/// An observer's session closed for idleness and opened again on a monitor that restarted meanwhile (its world
/// behind the steps the observer saw) is a lost link, the learner's to handle: no run is scored in another world.
#[test]
fn an_observer_session_opened_again_on_a_restarted_monitor_counts_as_lost() {
    use crate::raw_client::{RawClient, expect_error};
    use protocol::ErrorCode;
    use robot_client::link::{TcpBody, TcpMonitor};
    use robot_client::{Body, ClientError, Monitor};
    use sim::WalkingCommand;

    let config = monitor_server::Config {
        idle_timeout: std::time::Duration::from_millis(300),
        ..server_config(3, false)
    };
    let server = BackgroundServer::start(config.clone()).unwrap();
    let address = server.address();
    let mut monitor = TcpMonitor::connect(link(address)).expect("the observer's session");
    {
        let mut body = TcpBody::connect(link(address), None).expect("the robot's session");
        for _ in 0..3 {
            body.walk(WalkingCommand::MoveForward).expect("a period");
        }
    }
    assert_eq!(monitor.positions().expect("the positions").step, 3);
    let mut clock = RawClient::hello(address, "observer");
    let notice = clock.receive().expect("an idle-timeout notice");
    expect_error(&notice, None, ErrorCode::IdleTimeout);
    server.stop();
    let restarted = BackgroundServer::start_on(address, config).expect("the same port again");
    let lost = monitor
        .positions()
        .expect_err("a restarted world is not the one the observer saw");
    assert!(
        matches!(&lost, ClientError::ConnectionLost { reason, .. } if reason.contains("restarted")),
        "{lost:?}"
    );
    restarted.stop();
}
