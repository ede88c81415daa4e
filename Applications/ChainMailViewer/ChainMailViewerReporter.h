// Where the viewer's errors and notices go. The window asks its reporter, never QMessageBox
// directly, so that scripted runs (--quit) print to stderr instead of blocking on a modal
// dialog and tests record the messages.
#ifndef ChainMailViewerReporter_h
#define ChainMailViewerReporter_h

#include <QString>
#include <QStringList>

#include <functional>

class QWidget;

class ChainMailViewerReporter
{
public:
  virtual ~ChainMailViewerReporter() = default;
  // An error the user must see: `title` names the action, `message` the problem.
  virtual void Error(QWidget* parent, const QString& title, const QString& message) = 0;
  // A yes/no question (overwrite a file the viewer read, discard work ...). Default answer
  // for non-interactive reporters: `fallback`.
  virtual bool Ask(
    QWidget* parent, const QString& title, const QString& question, bool fallback) = 0;
  // Pick one of `choices` (a series, image or segmentation ...); -1 for cancel.
  virtual int Choose(QWidget* parent, const QString& title, const QString& question,
    const QStringList& choices, int fallback) = 0;
  int ErrorCount() const { return this->Errors; }

protected:
  int Errors = 0;
};

// Modal message boxes: the interactive application.
class ChainMailDialogReporter : public ChainMailViewerReporter
{
public:
  void Error(QWidget* parent, const QString& title, const QString& message) override;
  bool Ask(QWidget* parent, const QString& title, const QString& question, bool fallback) override;
  int Choose(QWidget* parent, const QString& title, const QString& question,
    const QStringList& choices, int fallback) override;
};

// One line on stderr per error; questions get their fallback: scripted runs.
class ChainMailStderrReporter : public ChainMailViewerReporter
{
public:
  void Error(QWidget* parent, const QString& title, const QString& message) override;
  bool Ask(QWidget* parent, const QString& title, const QString& question, bool fallback) override;
  int Choose(QWidget* parent, const QString& title, const QString& question,
    const QStringList& choices, int fallback) override;
};

// Records everything (tests); answers questions with a fixed answer.
class ChainMailRecordingReporter : public ChainMailViewerReporter
{
public:
  void Error(QWidget* parent, const QString& title, const QString& message) override;
  bool Ask(QWidget* parent, const QString& title, const QString& question, bool fallback) override;
  int Choose(QWidget* parent, const QString& title, const QString& question,
    const QStringList& choices, int fallback) override;
  QStringList Messages;
  QStringList Questions;
  // Run inside Ask, as events are while a modal dialog is open (a table editor losing focus
  // commits its text again, say).
  std::function<void()> WhileAsking;
  bool Answer = false;
  int Choice = 0;
};

#endif
